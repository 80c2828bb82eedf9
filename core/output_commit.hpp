#pragma once
// Putting finished outputs in place (docs/architecture.md, Safety of your data): the rules a
// target must pass before any work (check_output_target), and the all-or-none rename of
// finished partials (commit_outputs) that a lone AtomicPath and an OutputSet both use. An
// AtomicPath enlisted in a set talks to it through OutputCollector, so the writer's side
// (atomic_path.hpp) and the run's side (output_set.hpp) do not include each other.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace gd {

class OutputLock;

enum class OutputKind { File, Directory };

// One finished output waiting for its commit, with the lock on its target.
struct PendingOutput {
  std::filesystem::path partial, final_path;
  OutputKind kind;
  std::shared_ptr<OutputLock> lock;
};

// Where an AtomicPath enlists (OutputSet): claims its target when the writer starts, and takes
// the finished partial on the writer's commit().
class OutputCollector {
 public:
  virtual const std::string& tool() const = 0;
  // The same checks as for a declared output; a path may be claimed once.
  virtual void claim(const std::filesystem::path& output, OutputKind kind) = 0;
  virtual void adopt(PendingOutput output) = 0;

 protected:
  ~OutputCollector() = default;
};

// Throws an Error naming `target` when it may not be written as an output of `tool` (see
// atomic_path.hpp for the rules); does nothing when it may.
void check_output_target(const std::filesystem::path& target, OutputKind kind,
                         const std::string& tool);

// Renames every partial into place, or none: earlier targets are moved aside first, removed only
// after all renames succeeded, and put back on a failure. Folder outputs get their manifest
// (output_manifest.hpp). The locks are released at the end.
void commit_outputs(std::vector<PendingOutput>& outputs, const std::string& tool);

// Normalised absolute form used to compare paths that may not exist yet.
std::filesystem::path normalised_path(const std::filesystem::path& p);
// "out/" -> "out" (the folder a trailing separator names).
std::filesystem::path without_trailing_separator(const std::filesystem::path& p);

}  // namespace gd
