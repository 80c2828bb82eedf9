// libFuzzer target: the --config TOML reader of piv and track (CLI11's ConfigTOML, set up by
// core/cli.cpp's add_common_options), feeding options of every kind those CLIs declare
// (numbers, integers, strings, lists, flags, a subcommand-free app like theirs).
#include <cstdint>
#include <string>
#include <vector>

#include "core/cli.hpp"
#include "core/error.hpp"
#include "fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gd::fuzz::InputFile file(".toml");
  const std::string path = file.write(data, size).string();
  CLI::App app{"fuzz"};
  gd::CommonOptions common;
  gd::add_common_options(app, common, "");
  std::vector<std::string> inputs, outputs;
  double overlap = 0.5, scale = 0;
  int first = 0, stride = 1;
  std::string windows, mask;
  bool csv = false;
  app.add_option("inputs", inputs);
  app.add_option("-o,--output", outputs);
  app.add_option("--overlap", overlap);
  app.add_option("--scale", scale)->check(CLI::PositiveNumber);
  app.add_option("--first", first);
  app.add_option("--stride", stride)->check(CLI::Range(1, 1000000));
  app.add_option("--windows", windows);
  app.add_option("--mask", mask);
  app.add_flag("--csv", csv);
  std::vector<std::string> args{"fuzz", "--config", path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
  } catch (const gd::Error&) {
  }
  return 0;
}
