#include "core/checked_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include "core/error.hpp"
#include "core/io_error.hpp"

namespace gd {

namespace {
constexpr std::size_t kBufferBytes = 1 << 20;
}

CheckedFile::CheckedFile(const std::filesystem::path& path, std::string display)
    : display_(std::move(display)) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw Error(display_, "cannot open for writing: " + describe_errno(errno));
}

CheckedFile::~CheckedFile() {
  if (fd_ >= 0) ::close(fd_);
}

void CheckedFile::write(std::string_view data) {
  buffer_.append(data);
  if (buffer_.size() >= kBufferBytes) flush();
}

void CheckedFile::flush() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(display_, "write failed: " + describe_errno(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void CheckedFile::close() {
  if (fd_ < 0) return;
  flush();
  if (::fsync(fd_) != 0 && errno != EINVAL)  // EINVAL: a special file that cannot sync
    throw Error(display_, "write failed: " + describe_errno(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw Error(display_, "write failed: " + describe_errno(errno));
}

void write_file_checked(const std::filesystem::path& path, std::string_view data,
                        const std::string& display) {
  CheckedFile f(path, display);
  f.write(data);
  f.close();
}

void sync_file_checked(const std::filesystem::path& path, const std::string& display) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(display, "cannot reopen what was written: " + describe_errno(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err != EINVAL) throw Error(display, "write failed: " + describe_errno(err));
}

}  // namespace gd
