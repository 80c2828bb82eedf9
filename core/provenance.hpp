#pragma once
// What every output records about how it was made (docs/architecture.md, Conventions: Provenance).
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/calibration.hpp"

namespace gd {

class OutputSet;

struct Provenance {
  std::string tool;          // e.g. "piv"
  std::string version;       // gd::version()
  std::string command_line;  // argv joined, shell-quoted where needed
  Calibration calibration;
  std::map<std::string, std::string> extra;  // e.g. {"scenario", <toml text>}
  // When set, every writer given this provenance enlists its output here, and nothing lands
  // under a final name before outputs->commit() (core/output_set.hpp). Copies share the set.
  std::shared_ptr<OutputSet> outputs;

  static Provenance for_tool(std::string tool, int argc, const char* const* argv);
  nlohmann::json to_json() const;
};

// Joins argv into one copy-pasteable line (arguments with spaces or quotes are quoted).
std::string join_command_line(int argc, const char* const* argv);

}  // namespace gd
