#include "sim/io/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace gd::sim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockName = "lock";

pid_t read_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? static_cast<pid_t>(std::atol(buf)) : 0;
}

std::string in_progress(pid_t pid) {
  return "a run is in progress here (" +
         (pid > 0 ? "pid " + std::to_string(pid) : std::string("another process")) +
         "): wait for it to finish or stop it first";
}

}  // namespace

RunLock::RunLock(RunLock&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), created_(std::exchange(o.created_, false)) {}

RunLock& RunLock::operator=(RunLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    created_ = std::exchange(o.created_, false);
  }
  return *this;
}

RunLock::~RunLock() {
  if (fd_ >= 0) close(fd_);
}

RunLock RunLock::acquire(const fs::path& dir, bool create) {
  RunLock lock;
  if (create) {
    if (mkdir(dir.c_str(), 0777) == 0)
      lock.created_ = true;
    else if (errno != EEXIST)
      throw Error(dir.string(),
                  std::string("cannot create the parts folder: ") + std::strerror(errno));
  }
  if (!fs::is_directory(dir)) {
    if (fs::exists(dir)) throw Error(dir.string(), "exists and is not a folder");
    return lock;
  }
  const fs::path file = dir / kLockName;
  // The holder may remove the folder (a completed run) between our open and our flock: then
  // the file we locked is no longer the one at the path, and we start over.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == ENOENT && !create) return lock;  // the folder went away
      throw Error(file.string(), std::string("cannot open the lock file: ") + std::strerror(errno));
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const pid_t pid = read_pid(fd);
      close(fd);
      if (err == EWOULDBLOCK) throw Error(dir.string(), in_progress(pid));
      throw Error(file.string(), std::string("cannot lock: ") + std::strerror(err));
    }
    struct stat a {
    }, b{};
    if (fstat(fd, &a) != 0 || stat(file.c_str(), &b) != 0 || a.st_ino != b.st_ino ||
        a.st_dev != b.st_dev) {
      close(fd);
      if (create && !fs::exists(dir) && mkdir(dir.c_str(), 0777) == 0) lock.created_ = true;
      if (!create && !fs::exists(dir)) return lock;
      continue;
    }
    const std::string pid = std::to_string(getpid()) + "\n";
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) < 0) {
      // The pid is only for the message of a second process; the lock itself holds.
    }
    lock.fd_ = fd;
    return lock;
  }
  throw Error(file.string(), "the lock file keeps being replaced by another process");
}

}  // namespace gd::sim
