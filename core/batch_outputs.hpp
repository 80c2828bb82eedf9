#pragma once
// `--each` (several inputs as separate experiments): the output folder of each input inside the
// tool's output folder, named for the input: a file's stem (day1.avi → OUT/day1), a folder's
// name (frames/ → OUT/frames), a pattern's or glob's folder ('run3/%05d.png' → OUT/run3).
#include <string>
#include <vector>

namespace gd {

// gd::UsageError when two inputs would share a folder (naming both) or a name is empty.
std::vector<std::string> each_output_folders(const std::vector<std::string>& inputs,
                                             const std::string& output);

}  // namespace gd
