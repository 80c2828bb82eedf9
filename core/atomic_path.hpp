#pragma once
// No partial outputs (DESIGN.md, Conventions): work goes to a `.partial` name and is renamed
// to the final name only when complete, so an interrupted or failed run never leaves a file
// under the final name. Unwinding without commit() removes the partial.
#include <filesystem>

namespace gd {

class AtomicPath {
 public:
  enum class Kind { File, Directory };
  // `keep_extension`: the partial is `stem.partial.ext` instead of `name.partial`, for writers
  // that pick the container format from the extension (video).
  explicit AtomicPath(std::filesystem::path final_path, Kind kind = Kind::File,
                      bool keep_extension = false);
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;
  AtomicPath(AtomicPath&& other) noexcept;
  AtomicPath& operator=(AtomicPath&&) = delete;
  ~AtomicPath();

  const std::filesystem::path& partial() const { return partial_; }
  const std::filesystem::path& final_path() const { return final_; }
  bool committed() const { return committed_; }

  // Renames the partial to the final name (a directory replaces an existing one).
  void commit();
  // Removes the partial now (also done by the destructor when not committed).
  void discard() noexcept;

 private:
  std::filesystem::path final_;
  std::filesystem::path partial_;
  Kind kind_;
  bool committed_ = false;
  bool active_ = true;
};

}  // namespace gd
