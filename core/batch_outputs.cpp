#include "core/batch_outputs.hpp"

#include <filesystem>
#include <iostream>
#include <map>

#include "core/cli.hpp"
#include "core/error.hpp"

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

void run_each(const std::string& tool, const std::vector<std::string>& inputs,
              const std::string& output,
              const std::function<void(const std::string&, const std::string&)>& one) {
  // Names that collide are refused before any work.
  const auto folders = each_output_folders(inputs, output);
  std::error_code ec;
  const bool made = fs::create_directories(output, ec);
  if (ec) throw Error(output, "cannot make the output folder: " + ec.message());
  std::vector<std::string> failed;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    try {
      one(inputs[k], folders[k]);
    } catch (const UsageError&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << tool << ": error: " << e.what() << "\n";
      failed.push_back(inputs[k]);
    }
  }
  if (failed.empty()) return;
  if (made && fs::is_empty(output, ec)) fs::remove(output, ec);
  std::string list;
  for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
  throw Error(output, failed.size() == inputs.size()
                          ? "all " + std::to_string(inputs.size()) + " inputs failed (" + list + ")"
                          : std::to_string(failed.size()) + " of " + std::to_string(inputs.size()) +
                                " inputs failed (" + list + "); the others are written");
}

}  // namespace gd
