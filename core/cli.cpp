#include "core/cli.hpp"

#include <iostream>

#include "core/error.hpp"
#include "core/version.hpp"

namespace gd {

void add_common_options(CLI::App& app, CommonOptions& common, const std::string& example) {
  app.add_flag("-q,--quiet", common.quiet, "no progress output on stderr");
  app.set_version_flag("--version",
                       std::string(app.get_name()) + " (granudrop) " + std::string(version()));
  app.set_config("--config", "",
                 "read options from a TOML file (key = value, same names as the flags)");
  if (!example.empty()) app.footer("Example:\n  " + example);
}

int run_cli(const std::string& tool, CLI::App& app, int argc, char** argv,
            const std::function<void()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n"
              << "Run with --help for more information.\n";
    return kExitUsage;
  }
  try {
    body();
    return kExitOk;
  } catch (const UsageError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const Error& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace gd
