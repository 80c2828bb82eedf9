#pragma once
// No partial outputs, and nothing lost (docs/architecture.md, Safety of your data):
// - work goes to a partial beside the target whose name is unique to this run
//   (`name.partial-XXXXXX`, made with O_EXCL / mkdtemp), renamed to the final name only when
//   complete; unwinding without commit() removes it;
// - the target is locked (flock on `.name.lock`) from the start of the work to its commit, so a
//   second process writing the same output fails at once instead of silently replacing the
//   first one's result;
// - an existing target is checked before any work: a folder output may replace only an empty
//   folder or an earlier output of the same tool (marked by a `.granudrop-output` file); the
//   current folder, one above it and the home folder are refused; a file output never replaces
//   a folder. The old target is moved aside and removed only after the new one is in place.
// Outputs of one run that must land together are enlisted in an OutputSet.
#include <filesystem>
#include <memory>
#include <string>

#include "core/output_commit.hpp"

namespace gd {

class OutputLock;

class AtomicPath {
 public:
  using Kind = OutputKind;
  // `keep_extension`: the partial is `stem.partial-XXXXXX.ext` instead of `name.partial-XXXXXX`,
  // for writers that pick the container format from the extension (video, TIFF, PNG).
  // `set` (an OutputSet): commit() hands the finished partial to the set, which renames all its
  // outputs at once.
  explicit AtomicPath(std::filesystem::path final_path, Kind kind = Kind::File,
                      bool keep_extension = false, OutputCollector* set = nullptr);
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;
  AtomicPath(AtomicPath&& other) noexcept;
  AtomicPath& operator=(AtomicPath&&) = delete;
  ~AtomicPath();

  const std::filesystem::path& partial() const { return partial_; }
  const std::filesystem::path& final_path() const { return final_; }
  bool committed() const { return committed_; }

  // The partial is complete: renames it to the final name (replacing an earlier output), or,
  // when enlisted in a set, leaves that to OutputSet::commit().
  void commit();
  // Removes the partial now (also done by the destructor when not committed).
  void discard() noexcept;

 private:
  std::filesystem::path final_;
  std::filesystem::path partial_;
  Kind kind_;
  OutputCollector* set_ = nullptr;
  std::unique_ptr<OutputLock> lock_;
  bool committed_ = false;
  bool active_ = true;
};

}  // namespace gd
