#pragma once
// Shared helpers for the test suites: where the sources and ../shared live, temporary
// folders, and running the CLIs as a user would.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace gd::test {

std::filesystem::path source_dir();
// ../shared next to the checkout, or $GD_SHARED_DIR.
std::filesystem::path shared_dir();
// A path under ../shared/real; empty when the folder is absent.
std::filesystem::path real_data(const std::string& relative);
// A built program under build/bin.
std::filesystem::path tool(const std::string& name);

// A fresh folder, removed with everything in it when the object goes.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct ProcessResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs a shell command line, capturing stdout and stderr separately.
ProcessResult run_command(const std::string& command_line);

// Lists every file under `dir` (for "nothing partial left behind" checks).
std::vector<std::string> list_files(const std::filesystem::path& dir);
// Waits up to `seconds` for a file to appear (a checkpoint of a run in another process). The
// bound only stops a hang: under the sanitizers, beside another test, a run can take minutes
// to write its third segment (60 s was once too short).
bool wait_for_file(const std::filesystem::path& p, double seconds = 300);
// Whether a partial output or an output lock is left anywhere under `dir`.
bool has_partials(const std::filesystem::path& dir);
// `mpirun ... -np N` with the flags a test machine needs: root in a container, more ranks
// than cores, no cross-memory attach (often not permitted in containers), and under ASan the
// ranks without leak checking (Open MPI's unloaded plugins leave leaks LeakSanitizer cannot
// attribute to a module; every test that runs sim without mpirun still checks for leaks).
std::vector<std::string> mpirun_args(int np);

}  // namespace gd::test

// Skips the current test with a clear message when a ../shared/real dataset is absent.
#define GD_REQUIRE_REAL(var, relative)                               \
  const std::filesystem::path var = ::gd::test::real_data(relative); \
  if (var.empty())                                                   \
  GTEST_SKIP() << "real data absent: ../shared/real/" << (relative)  \
               << " (set GD_SHARED_DIR to the shared folder to run this test)"
