#pragma once
// A file written through POSIX calls whose every result is checked, up to fsync and close, so
// a full disk or a lost permission surfaces as an Error naming the output and strerror's reason
// instead of a short or empty file behind an exit code 0 (std::ofstream keeps no errno).
#include <filesystem>
#include <string>
#include <string_view>

namespace gd {

class CheckedFile {
 public:
  // Opens `path` for writing, truncating it; errors name `display` (the output's final name).
  CheckedFile(const std::filesystem::path& path, std::string display);
  ~CheckedFile();  // closes without checks: only reached on the way out of a failure
  CheckedFile(const CheckedFile&) = delete;
  CheckedFile& operator=(const CheckedFile&) = delete;

  void write(std::string_view data);
  // Flushes, fsyncs and closes; throws on any failure.
  void close();

 private:
  void flush();
  int fd_ = -1;
  std::string display_;
  std::string buffer_;
};

// Writes `data` to `path` in one go through a CheckedFile.
void write_file_checked(const std::filesystem::path& path, std::string_view data,
                        const std::string& display);
// fsyncs an existing file that a library wrote, so a delayed write error (ENOSPC on a file
// system with delayed allocation) is seen before the output is committed.
void sync_file_checked(const std::filesystem::path& path, const std::string& display);

}  // namespace gd
