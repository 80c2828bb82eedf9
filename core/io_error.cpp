#include "core/io_error.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cctype>
#include <cstring>

namespace gd {

namespace fs = std::filesystem;

std::string describe_errno(int err) {
  std::string s = std::strerror(err);
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

std::string diagnose_write_failure(const fs::path& path) {
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) == 0) {
    if (st.f_flag & ST_RDONLY) return describe_errno(EROFS);
    // A writer that failed silently on a full disk leaves (almost) no free block behind.
    const unsigned long long free_bytes =
        static_cast<unsigned long long>(st.f_bavail) * static_cast<unsigned long long>(st.f_frsize);
    if (free_bytes < 64ull * 1024) return describe_errno(ENOSPC);
  }
  if (::access(dir.c_str(), W_OK) != 0) return describe_errno(EACCES);
  return {};
}

std::string write_failure_reason(const fs::path& path, int err, const std::string& fallback) {
  if (err != 0) return describe_errno(err);
  std::string d = diagnose_write_failure(path);
  return d.empty() ? fallback : d;
}

}  // namespace gd
