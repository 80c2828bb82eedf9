#pragma once
// What every granudrop CLI shares: --quiet, --version, --config FILE (TOML, CLI11's format),
// an example in --help, and the error contract of docs/architecture.md: `tool: error: <where>:
// <reason>`, exit 1 for runtime errors, exit 2 for usage errors.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/error.hpp"
#include "core/provenance.hpp"

namespace gd {

struct CommonOptions {
  bool quiet = false;
};

// `example` is shown at the end of --help, one command per line.
void add_common_options(CLI::App& app, CommonOptions& common, const std::string& example);

// Parses argv and runs `body`; maps exceptions to messages and exit codes. Outputs begun by
// `body` are atomic, so unwinding removes them.
// `renamed`: old flag spellings that still work for one release (old, new): each use prints a
// one-line note on stderr, so that scripts keep running while they are updated.
struct RenamedFlag {
  std::string old_name, new_name;
};
int run_cli(const std::string& tool, CLI::App& app, int argc, char** argv,
            const std::function<void()>& body, const std::vector<RenamedFlag>& renamed = {});

// Checks a --config TOML file against the options of `app` (and of its subcommands, as
// [subcommand] tables) before CLI11 reads it: a syntax error or an unknown key is a usage
// error naming the file and the key, with the closest option suggested. CLI11 would ignore both.
void check_config_file(const CLI::App& app, const std::string& file);

// Validators whose messages read well ("must be > 0, got -1"; no DBL_MAX in 309 digits) and
// that refuse nan and inf, for every numeric flag of every tool.
CLI::Validator positive_number();
CLI::Validator non_negative_number();
CLI::Validator finite_number();

// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntime = 1;
inline constexpr int kExitUsage = 2;

}  // namespace gd
