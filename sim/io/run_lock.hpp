#pragma once
// One `sim` process per run: an exclusive flock(2) on <run.h5>.parts/lock, held from before the
// run touches its parts folder until it exits. A second `sim run` or `--resume` on the same
// output fails at once, naming the folder and the holder's pid, and touches nothing. The kernel
// drops the lock when the holder dies, even by SIGKILL, so a crashed run never stays locked.
#include <filesystem>

namespace gd::sim {

class RunLock {
 public:
  // Takes the lock of `parts_dir`, creating the folder (not its parents) when `create` is set;
  // throws gd::Error `parts_dir: a run is in progress here (pid N)` when another process holds
  // it. Without `create`, a missing folder gives an unlocked, empty RunLock.
  static RunLock acquire(const std::filesystem::path& parts_dir, bool create);
  RunLock() = default;
  RunLock(RunLock&& o) noexcept;
  RunLock& operator=(RunLock&& o) noexcept;
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  ~RunLock();

  bool held() const { return fd_ >= 0; }
  // Whether this process created the parts folder (so a run that fails before its first
  // checkpoint may remove it again).
  bool created_folder() const { return created_; }

 private:
  int fd_ = -1;
  bool created_ = false;
};

}  // namespace gd::sim
