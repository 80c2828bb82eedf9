#include "tests/support/test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace gd::test {

namespace fs = std::filesystem;

fs::path source_dir() {
  return GD_SOURCE_DIR;
}

fs::path shared_dir() {
  if (const char* env = std::getenv("GD_SHARED_DIR"); env && *env) return env;
  return fs::weakly_canonical(source_dir() / ".." / "shared");
}

fs::path real_data(const std::string& relative) {
  const fs::path p = shared_dir() / "real" / relative;
  return fs::exists(p) ? p : fs::path();
}

fs::path tool(const std::string& name) {
  return fs::path(GD_BIN_DIR) / name;
}

TempDir::TempDir() {
  std::random_device rd;
  const fs::path base = fs::temp_directory_path();
  for (int i = 0; i < 100; ++i) {
    fs::path p = base / ("gd-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    if (fs::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

ProcessResult run_command(const std::string& command_line) {
  TempDir tmp;
  const std::string cmd =
      "(" + command_line + ") >" + (tmp / "out").string() + " 2>" + (tmp / "err").string();
  const int status = std::system(cmd.c_str());
  ProcessResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(tmp / "out");
  r.err = slurp(tmp / "err");
  return r;
}

std::vector<std::string> list_files(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    v.push_back(fs::relative(e.path(), dir).string());
  std::sort(v.begin(), v.end());
  return v;
}

bool has_partials(const fs::path& dir) {
  for (const auto& f : list_files(dir))
    if (f.find(".partial") != std::string::npos || f.ends_with(".lock")) return true;
  return false;
}

bool wait_for_file(const fs::path& p, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(p)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return fs::exists(p);
}

std::vector<std::string> mpirun_args(int np) {
  std::vector<std::string> a{"mpirun",
                             "--allow-run-as-root",
                             "--oversubscribe",
                             "--mca",
                             "btl_vader_single_copy_mechanism",
                             "none",
                             "-np",
                             std::to_string(np)};
#if defined(__SANITIZE_ADDRESS__)
  const char* asan = std::getenv("ASAN_OPTIONS");
  a.push_back("-x");
  a.push_back(std::string("ASAN_OPTIONS=") + (asan && *asan ? std::string(asan) + ":" : "") +
              "detect_leaks=0");
#endif
  return a;
}

}  // namespace gd::test
