#pragma once
// An exclusive, advisory lock on an output path for the life of the object: flock on a hidden
// `.name.lock` file beside it, holding the owner's pid. A lock left by a killed process is
// released by the kernel, so there is no stale lock to clear by hand.
#include <filesystem>

namespace gd {

class OutputLock {
 public:
  // Throws an Error naming `target` when another process holds its lock.
  explicit OutputLock(const std::filesystem::path& target);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  static std::filesystem::path lock_path(const std::filesystem::path& target);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace gd
