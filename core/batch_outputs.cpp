#include "core/batch_outputs.hpp"

#include <filesystem>
#include <map>

#include "core/cli.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

std::string folder_name(const std::string& input) {
  fs::path p(input);
  if (!p.has_filename()) p = p.parent_path();  // "frames/" -> "frames"
  const std::string name = p.filename().string();
  // A frame pattern or glob names its frames, not the experiment: its folder does.
  if (name.find_first_of("%*?[") != std::string::npos) return p.parent_path().filename().string();
  std::error_code ec;
  return fs::is_directory(p, ec) ? name : p.stem().string();
}

}  // namespace

std::vector<std::string> each_output_folders(const std::vector<std::string>& inputs,
                                             const std::string& output) {
  std::vector<std::string> out;
  std::map<std::string, std::string> taken;  // folder -> input
  for (const auto& in : inputs) {
    const std::string name = folder_name(in);
    if (name.empty() || name == "." || name == "..")
      throw UsageError("--each: " + in + ": no name to give its output folder");
    const std::string folder = (fs::path(output) / name).string();
    if (const auto it = taken.find(folder); it != taken.end())
      throw UsageError("--each: " + it->second + " and " + in + " would both be written to " +
                       folder + ": rename one");
    taken[folder] = in;
    out.push_back(folder);
  }
  return out;
}

}  // namespace gd
