#include "core/provenance.hpp"

#include <nlohmann/json.hpp>

#include "core/version.hpp"

namespace gd {

std::string join_command_line(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    const bool plain = !a.empty() && a.find_first_of(" \t\"'\\$`*?") == std::string::npos;
    if (i) line += ' ';
    if (plain) {
      line += a;
    } else {
      line += '\'';
      for (char ch : a) line += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
      line += '\'';
    }
  }
  return line;
}

Provenance Provenance::for_tool(std::string tool, int argc, const char* const* argv) {
  Provenance p;
  p.tool = std::move(tool);
  p.version = std::string(gd::version());
  p.command_line = join_command_line(argc, argv);
  return p;
}

nlohmann::json Provenance::to_json() const {
  nlohmann::json j;
  j["tool"] = tool;
  j["version"] = version;
  j["command_line"] = command_line;
  j["calibration"] = calibration.to_json();
  for (const auto& [k, v] : extra) j[k] = v;
  return j;
}

}  // namespace gd
