#include "core/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include "core/error.hpp"
#include "core/io_error.hpp"

namespace gd {

namespace fs = std::filesystem;

fs::path OutputLock::lock_path(const fs::path& target) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "." + s + ".lock".
  std::string name = ".";
  name.append(target.filename().string());
  name.append(".lock");
  return target.parent_path() / name;
}

OutputLock::OutputLock(const fs::path& target) : path_(lock_path(target)) {
  // The holder unlinks the file before closing it, so a waiter may lock an unlinked inode:
  // retry until the locked file is the one under the name.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw Error(target.string(), "cannot create the lock " + path_.filename().string() + ": " +
                                       describe_errno(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      const std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "?";
      throw Error(target.string(), "is being written by another process (pid " + pid +
                                       "); wait for it to finish or choose another name");
    }
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
        held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
      const std::string pid = std::to_string(::getpid());
      if (::ftruncate(fd, 0) != 0 ||
          ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        const int err = errno;
        ::unlink(path_.c_str());
        ::close(fd);
        throw Error(target.string(), "cannot write the lock: " + describe_errno(err));
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw Error(target.string(), "cannot lock: the lock file keeps changing");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace gd
