#pragma once
// Why a file operation failed, in the words of strerror ("No space left on device",
// "Permission denied"), for the `tool: error: <file>: <reason>` line (docs/architecture.md,
// Safety of your data). Libraries that hide errno (OpenCV's writers, libtiff) are diagnosed
// from the file system instead.
#include <filesystem>
#include <string>

namespace gd {

// strerror(err), lower-cased first letter ("no space left on device").
std::string describe_errno(int err);
// The likely reason a write under `path` failed when the library did not say: a full file
// system, a read-only one, or no write permission on the folder; empty when none applies.
std::string diagnose_write_failure(const std::filesystem::path& path);
// `errno` now if it is set, else diagnose_write_failure(path), else `fallback`.
std::string write_failure_reason(const std::filesystem::path& path, int err,
                                 const std::string& fallback);

}  // namespace gd
