// Full disks (docs/architecture.md, Safety of your data): each tool that writes HDF5 or MAT-files
// (piv .h5 and .mat in both versions, sim prepare, sim run with its final assembly, sim render with its truth) run with its
// output on a tmpfs too small for it, at sizes that make it fail in each phase (creating the
// file, the first rows, the middle, the metadata at close, the sidecar, the assembly). Each must
// exit 1 with "no space left on device" naming the file, never crash (libhdf5 1.10 crashed on a
// close retried after a failed flush), leave no partial or lock behind, and land nothing when it
// fails. Needs a tmpfs mount (root, as on the CI machine); skipped with a message elsewhere.
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/test_support.hpp"

namespace gd {
namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

class SmallDisk {
 public:
  SmallDisk(const fs::path& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir_);
    const std::string opt = "size=" + size;
    ok_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, opt.c_str()) == 0;
  }
  ~SmallDisk() {
    if (ok_) ::umount(dir_.c_str());
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  bool ok() const { return ok_; }

 private:
  fs::path dir_;
  bool ok_ = false;
};

bool can_mount(const fs::path& where) {
  const SmallDisk d(where, "16k");
  return d.ok();
}

// Runs `cmd` (with @ for the small disk's folder) on tmpfs disks of each size; every run either
// succeeds with all of `outputs` complete or fails cleanly with nothing.
// `elsewhere`: outputs of the same run on another disk, which must land exactly when it succeeds.
// `scratch`: what a failed try may keep on another disk (a run's checkpoints), cleared each time.
void check_sizes(const std::string& cmd, const std::vector<std::string>& sizes,
                 const std::vector<std::string>& outputs,
                 const std::vector<fs::path>& elsewhere = {},
                 const std::vector<fs::path>& scratch = {}) {
  TempDir tmp;
  const fs::path disk = tmp / "disk";
  if (!can_mount(disk)) GTEST_SKIP() << "cannot mount a tmpfs here (needs root): not checked";
  int failed = 0;
  for (const auto& size : sizes) {
    SCOPED_TRACE(cmd + " on " + size);
    const SmallDisk d(disk, size);
    ASSERT_TRUE(d.ok());
    std::string c = cmd;
    for (std::size_t at; (at = c.find('@')) != std::string::npos;) c.replace(at, 1, disk.string());
    for (const auto& e : elsewhere) fs::remove(e);
    for (const auto& e : scratch) fs::remove_all(e);
    const auto r = gd::test::run_command(c + " < /dev/null");
    const auto left = gd::test::list_files(disk);
    for (const auto& e : elsewhere) EXPECT_EQ(fs::exists(e), r.exit_code == 0) << e;
    if (r.exit_code == 0) {
      for (const auto& o : outputs) EXPECT_TRUE(fs::exists(disk / o)) << o;
      EXPECT_FALSE(gd::test::has_partials(disk));
      continue;
    }
    ++failed;
    EXPECT_EQ(r.exit_code, 1) << r.err;  // not a signal (128 + n)
    EXPECT_NE(r.err.find("no space left on device"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(disk.string()), std::string::npos) << "names the file: " << r.err;
    EXPECT_EQ(r.err.find("H5Dclose failed"), std::string::npos) << "HDF5's noise: " << r.err;
    // Nothing lands and nothing is left, except a run's parts folder when it holds a checkpoint
    // to resume from (sim run keeps what can be resumed, and says how).
    bool resumable = false;
    for (const auto& f : left) resumable |= f.find(".parts/checkpoint-") != std::string::npos;
    if (resumable) {
      EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
    }
    for (const auto& f : left)
      EXPECT_TRUE(resumable && f.find(".parts") != std::string::npos) << "left behind: " << f;
  }
  EXPECT_GE(failed, 2) << "the sizes no longer make it fail: pick smaller ones";
}

fs::path clip() {
  return gd::test::source_dir() / "data_samples/sim_clip/clip.avi";
}

TEST(FullDisk, PivFieldFile) {
  check_sizes(gd::test::tool("piv").string() + " " + clip().string() + " -o @/f.h5 -q",
              {"16k", "64k", "160k", "400k", "4m"}, {"f.h5", "f.xdmf"});
}

TEST(FullDisk, PivMatFile) {
  check_sizes(gd::test::tool("piv").string() + " " + clip().string() + " -o @/f.mat -q",
              {"16k", "64k", "160k", "4m"}, {"f.mat"});
}

// matio's v7.3 writer is HDF5 underneath: the same checks.
TEST(FullDisk, PivMatFileVersion73) {
  check_sizes(gd::test::tool("piv").string() + " " + clip().string() +
                  " -o @/f.mat --mat-version 7.3 -q",
              {"16k", "64k", "160k", "4m"}, {"f.mat"});
}

TEST(FullDisk, PivPlotLeavesNoGnuplotScript) {
  TempDir tmp;
  // The field on the real disk lands only with its plot (all or none).
  check_sizes(gd::test::tool("piv").string() + " " + clip().string() + " -o " +
                  (tmp / "f.h5").string() + " -q --plot @/f.png",
              {"16k", "160k", "4m"}, {"f.png"}, {tmp / "f.h5"});
}

TEST(FullDisk, SimRunAndItsAssembly) {
  TempDir cache;
  const std::string sim = gd::test::tool("sim").string();
  const std::string ci = (gd::test::source_dir() / "sim/scene/presets/ci.toml").string();
  const auto prep =
      gd::test::run_command(sim + " prepare " + ci + " -q -o " + (cache / "pk.h5").string() +
                            " --cache-dir " + (cache / "c").string());
  ASSERT_EQ(prep.exit_code, 0) << prep.err;
  // 16k: the first segment; 600k: a later segment; 1m–1200k: the final assembly of run.h5.
  check_sizes(sim + " run " + ci + " -o @/r.h5 -q --set run.duration=0.05 --cache-dir " +
                  (cache / "c").string(),
              {"16k", "600k", "1m", "1200k", "8m"}, {"r.h5", "r.xdmf"});
}

TEST(FullDisk, SimRenderClipAndTruthTogether) {
  TempDir tmp;
  const std::string sim = gd::test::tool("sim").string();
  const std::string ci = (gd::test::source_dir() / "sim/scene/presets/ci.toml").string();
  const auto run =
      gd::test::run_command(sim + " run " + ci + " -q -o " + (tmp / "ci.h5").string() +
                            " --set run.duration=0.05 --cache-dir " + (tmp / "c").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  check_sizes(sim + " render " + (tmp / "ci.h5").string() + " -q -o @/c.avi --truth @/t.h5",
              {"16k", "64k", "160k", "4m"}, {"c.avi", "t.h5"});
}

// `sim run --render c.avi --truth t.h5`: the run file and its sidecar land only with the clip and
// the truth (here on the small disk while the run file is on a roomy one).
TEST(FullDisk, SimRunLandsOnlyWithItsLiveClip) {
  TempDir tmp;
  const std::string sim = gd::test::tool("sim").string();
  const std::string ci = (gd::test::source_dir() / "sim/scene/presets/ci.toml").string();
  // A failure keeps the run's checkpoints beside r.h5 (the run is not lost): cleared each time.
  check_sizes(sim + " run " + ci + " -q -o " + (tmp / "r.h5").string() +
                  " --set run.duration=0.05 --cache-dir " + (tmp / "c").string() +
                  " --render @/c.avi --truth @/t.h5 --scale 0.2",
              {"16k", "160k", "8m"}, {"c.avi", "t.h5"}, {tmp / "r.h5", tmp / "r.xdmf"},
              {tmp / "r.h5.parts"});
}

// `sim umf -o u.csv --plot u.png`: the table lands only with its plot.
TEST(FullDisk, SimUmfTableLandsOnlyWithItsPlot) {
  TempDir tmp;
  const std::string sim = gd::test::tool("sim").string();
  const std::string ci = (gd::test::source_dir() / "sim/scene/presets/ci.toml").string();
  check_sizes(sim + " umf " + ci + " -q -o " + (tmp / "u.csv").string() +
                  " --points 4 --relax 0.02 --plot @/u.png --cache-dir " + (tmp / "c").string(),
              {"4k", "16k", "4m"}, {"u.png"}, {tmp / "u.csv"});
}

}  // namespace
}  // namespace gd
