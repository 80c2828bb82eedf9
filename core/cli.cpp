#include "core/cli.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <tiffio.h>
#include <toml++/toml.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "core/suggest.hpp"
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

namespace {

std::vector<std::string> option_keys(const CLI::App& app) {
  std::vector<std::string> keys;
  for (const CLI::Option* o : app.get_options()) {
    for (const auto& n : o->get_lnames()) keys.push_back(n);
    if (!o->get_name(true, false).empty() && o->get_lnames().empty())
      keys.push_back(o->get_name(true, false));
  }
  return keys;
}

void check_table(const CLI::App& app, const toml::table& t, const std::string& file,
                 const std::string& prefix) {
  const auto keys = option_keys(app);
  for (const auto& [k, node] : t) {
    std::string key(k.str());
    if (const auto* sub = node.as_table()) {
      const CLI::App* sc = nullptr;
      for (const CLI::App* c : app.get_subcommands({}))
        if (c->get_name() == key) sc = c;
      if (!sc) throw UsageError(file + ": [" + prefix + key + "]: unknown section");
      check_table(*sc, *sub, file, prefix + key + ".");
      continue;
    }
    std::string norm = key;
    for (auto& c : norm)
      if (c == '_') c = '-';
    const bool known = std::find(keys.begin(), keys.end(), key) != keys.end() ||
                       std::find(keys.begin(), keys.end(), norm) != keys.end();
    if (!known)
      throw UsageError(file + ": " + prefix + key + ": unknown option" + did_you_mean(norm, keys));
  }
}

// The value of --config in argv, or empty.
std::string config_argument(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    if (a == "--config" && i + 1 < argc) return argv[i + 1];
    if (a.rfind("--config=", 0) == 0) return a.substr(9);
  }
  return {};
}

CLI::Validator number_check(const std::string& name, bool (*ok)(double), const std::string& rule) {
  return CLI::Validator(
      [ok, rule](std::string& text) {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size()) return "must be a number, got '" + text + "'";
        if (!std::isfinite(v) || !ok(v)) return "must be " + rule + ", got " + text;
        return std::string();
      },
      name);
}

}  // namespace

void check_config_file(const CLI::App& app, const std::string& file) {
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    std::ostringstream what;
    what << file << ": line " << e.source().begin.line << ": " << e.description();
    throw UsageError(what.str());
  }
  check_table(app, root, file, "");
}

CLI::Validator positive_number() {
  return number_check(
      "> 0", [](double v) { return v > 0; }, "a finite number > 0");
}
CLI::Validator non_negative_number() {
  return number_check(
      ">= 0", [](double v) { return v >= 0; }, "a finite number >= 0");
}
CLI::Validator finite_number() {
  return number_check(
      "finite", [](double) { return true; }, "a finite number");
}

namespace {

// Every long and short option name of `app` and its subcommands, spelt as typed ("--windows").
void option_names(const CLI::App& app, std::vector<std::string>& out) {
  for (const CLI::Option* o : app.get_options()) {
    for (const auto& l : o->get_lnames()) out.push_back("--" + l);
    for (const auto& s : o->get_snames()) out.push_back("-" + s);
  }
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    option_names(*sub, out);
}

// "--windws: unknown option (did you mean '--windows'?)" for the first word of the command line
// that looks like a flag and is none of the tool's, or empty. CLI11 would report a required
// option missing first, which misleads when a typo is what hid it.
std::string unknown_flag(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> known;
  option_names(app, known);
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    if (w == "--") break;
    // Not flags: "-", negative numbers ("-2,1", "-.5").
    if (w.size() < 2 || w[0] != '-' || std::isdigit(static_cast<unsigned char>(w[1])) ||
        w[1] == '.')
      continue;
    const std::string flag = w.substr(0, w.find('='));
    if (flag.size() == 2 || std::find(known.begin(), known.end(), flag) != known.end()) continue;
    return flag + ": unknown option" + did_you_mean(flag, known);
  }
  return {};
}

}  // namespace

int run_cli(const std::string& tool, CLI::App& app, int argc, char** argv,
            const std::function<void()>& body, const std::vector<RenamedFlag>& renamed) {
  // The usage line names the tool, not the path it was started by.
  if (app.get_name().empty()) app.name(tool);
  try {
    if (const std::string cfg = config_argument(argc, argv); !cfg.empty()) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(cfg, ec))
        throw UsageError(cfg + ": --config: no such file");
      check_config_file(app, cfg);
    }
  } catch (const UsageError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    const std::string unknown = unknown_flag(app, argc, argv);
    std::cerr << tool << ": error: " << (unknown.empty() ? e.what() : unknown) << "\n"
              << "Run with --help for more information.\n";
    return kExitUsage;
  }
  for (int i = 1; i < argc; ++i) {
    const std::string w = std::string(argv[i]).substr(0, std::string(argv[i]).find('='));
    if (w == "--") break;
    for (const auto& r : renamed)
      if (w == r.old_name)
        std::cerr << tool << ": note: " << r.old_name << " is now " << r.new_name
                  << " (the old name works until the next release)\n";
  }
  install_interrupt_handlers();
  // Library chatter (OpenCV's log) would come before the tool's own one-line error.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  TIFFSetWarningHandler(nullptr);  // libtiff's messages too: the failure is reported once, by us
  TIFFSetErrorHandler(nullptr);
  try {
    body();
    return kExitOk;
  } catch (const std::bad_alloc&) {
    std::cerr << tool
              << ": error: out of memory (the input or the settings need more memory "
                 "than this machine has)\n";
    return kExitRuntime;
  } catch (const cv::Exception& e) {
    if (e.code == cv::Error::StsNoMem) {
      std::cerr << tool << ": error: out of memory (OpenCV could not allocate an image)\n";
    } else {
      std::cerr << tool << ": error: OpenCV: " << e.err << "\n";
    }
    return kExitRuntime;
  } catch (const Interrupted& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return 128 + e.signal();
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
