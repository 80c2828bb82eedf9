#include "core/output_manifest.hpp"

#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "core/checked_file.hpp"
#include "core/error.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

// The header line after the tool's name; its presence says the list below is complete.
constexpr const char* kListHeader = "# entries written (a size, or 'dir'), then the path:";

// Relative path -> size ("dir" for folders) of everything under `dir` but the marker.
std::map<std::string, std::string> entries_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const fs::path rel = it->path().lexically_relative(dir);
    if (rel == kOutputMarker) continue;
    std::error_code e2;
    const auto st = it->symlink_status(e2);
    if (fs::is_directory(st))
      out[rel.generic_string()] = "dir";
    else if (fs::is_regular_file(st))
      out[rel.generic_string()] = std::to_string(fs::file_size(it->path(), e2));
    else
      out[rel.generic_string()] = "other";
  }
  if (ec) throw Error(dir.string(), "cannot list the folder: " + ec.message());
  return out;
}

}  // namespace

void write_output_manifest(const fs::path& dir, const std::string& display) {
  std::string tool;
  {
    std::ifstream f(dir / kOutputMarker);
    std::getline(f, tool);
  }
  std::ostringstream s;
  s << (tool.empty() ? "granudrop" : tool) << '\n' << kListHeader << '\n';
  for (const auto& [path, size] : entries_of(dir)) s << size << ' ' << path << '\n';
  write_file_checked(dir / kOutputMarker, s.str(), display);
}

std::optional<std::string> foreign_entry(const fs::path& dir) {
  std::ifstream f(dir / kOutputMarker);
  std::string tool, line;
  if (!std::getline(f, tool) || !std::getline(f, line) || line != kListHeader) return {};
  if (tool.empty()) tool = "granudrop";
  std::map<std::string, std::string> listed;
  while (std::getline(f, line)) {
    const auto sp = line.find(' ');
    if (sp == std::string::npos) continue;
    listed[line.substr(sp + 1)] = line.substr(0, sp);
  }
  for (const auto& [path, size] : entries_of(dir)) {
    const auto it = listed.find(path);
    if (it == listed.end()) return path + " (not written by " + tool + ")";
    if (it->second != size) return path + " (changed since " + tool + " wrote it)";
  }
  return {};
}

}  // namespace gd
