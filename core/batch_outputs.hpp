#pragma once
// `--each` (several inputs as separate experiments): the output folder of each input inside the
// tool's output folder, named for the input: a file's stem (day1.avi → OUT/day1), a folder's
// name (frames/ → OUT/frames), a pattern's or glob's folder ('run3/%05d.png' → OUT/run3).
#include <functional>
#include <string>
#include <vector>

namespace gd {

// gd::UsageError when two inputs would share a folder (naming both) or a name is empty.
std::vector<std::string> each_output_folders(const std::vector<std::string>& inputs,
                                             const std::string& output);

// Runs `one(input, folder)` for every input into its folder under `output` (made here when
// missing, and removed again when nothing landed in it). A failed input is reported on stderr
// as "tool: error: ..." and the others go on; then gd::Error naming `output` and the failed
// inputs. A UsageError stops at once: it is the same for every input.
void run_each(const std::string& tool, const std::vector<std::string>& inputs,
              const std::string& output,
              const std::function<void(const std::string& input, const std::string& folder)>& one);

}  // namespace gd
