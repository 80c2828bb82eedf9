// `sim check`'s estimate (sim/io/run_estimate.hpp) against what runs measure: the particle count
// and run file of the `ci` preset, its stepping wall time (within 2×: the machine is shared), and
// the peak resident memory of a 39,000-particle gas run (within ±30 %).
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/h5_file.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

namespace gd::sim {
namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

struct Measured {
  int exit_code = -1;
  double peak_rss = 0;  // bytes
  std::string err;
};

// Runs sim with its stderr to a file and returns its own peak RSS (wait4's rusage).
Measured run_measured(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{gd::test::tool("sim").string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  Measured m;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) return m;
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  m.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  m.peak_rss = static_cast<double>(ru.ru_maxrss) * 1024.0;
  std::ifstream in(log);
  m.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return m;
}

nlohmann::json check_json(const std::string& args) {
  const auto r = gd::test::run_command(gd::test::tool("sim").string() + " check " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// "sim: ci.h5: 968 particles, 30000 steps (t = 0.3 s), 16 snapshots, 1.2e+07 particle-steps/s"
double stepping_seconds(const std::string& err, double& particles) {
  const std::regex re(R"((\d+) particles, (\d+) steps .*, ([0-9.e+]+) particle-steps/s)");
  std::smatch m;
  if (!std::regex_search(err, m, re)) return -1;
  particles = std::stod(m[1]);
  return particles * std::stod(m[2]) / std::stod(m[3]);
}

TEST(RunEstimate, CiPresetCountsFileSizeAndWallTime) {
  TempDir tmp;
  const fs::path ci = gd::test::source_dir() / "sim/scene/presets/ci.toml";
  const std::string cache = " --cache-dir " + (tmp / "cache").string();
  // Before the packing exists: an estimate from the packing spec, and the first calibration.
  const auto before = check_json(ci.string() + cache);
  const auto& eb = before["estimate"];
  EXPECT_TRUE(eb["packing_to_prepare"].get<bool>());
  EXPECT_FALSE(eb["calibration"]["from_cache"].get<bool>());
  // Existing fields stay.
  for (const char* k : {"file", "box_m", "dt_s", "steps", "types", "gas", "droplet"})
    EXPECT_TRUE(before.contains(k)) << k;

  const auto prep =
      gd::test::run_command(gd::test::tool("sim").string() + " prepare " + ci.string() + " -q -o " +
                            (tmp / "pk.h5").string() + cache);
  ASSERT_EQ(prep.exit_code, 0) << prep.err;
  const std::string run_set = " --set run.duration=0.2";
  const auto j = check_json(ci.string() + cache + run_set);
  const auto& e = j["estimate"];
  EXPECT_TRUE(e["calibration"]["from_cache"].get<bool>());  // cached per machine and threads
  EXPECT_EQ(e["particles_from"], "cached packing");
  const double n = e["particles"].get<double>();
  // The spec's estimate was within its stated ±10 % of the count poured.
  EXPECT_NEAR(eb["particles"].get<double>(), n, 0.1 * n);
  EXPECT_EQ(e["gas_cell_count"].get<long>(), 4 * 6 * 2);
  EXPECT_EQ(e["steps"].get<long>(), 20000);
  EXPECT_EQ(e["snapshots"].get<long>(), 11);
  EXPECT_EQ(e["gas_couplings"].get<long>(), 2000);

  const Measured m =
      run_measured({"run", ci.string(), "-o", (tmp / "ci.h5").string(), "--cache-dir",
                    (tmp / "cache").string(), "--set", "run.duration=0.2"},
                   tmp / "run.log");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  double particles = 0;
  const double wall = stepping_seconds(m.err, particles);
  ASSERT_GT(wall, 0) << m.err;
  EXPECT_EQ(particles, n);
  const double est = e["wall_seconds"]["run"].get<double>();
  EXPECT_GT(est, wall / 2) << "estimate " << est << " s, measured " << wall << " s";
  EXPECT_LT(est, wall * 2) << "estimate " << est << " s, measured " << wall << " s";
  // The run file: the uncompressed estimate is an upper bound, and not a vacuous one.
  const double bytes = static_cast<double>(fs::file_size(tmp / "ci.h5"));
  EXPECT_LE(bytes, e["run_file_bytes_max"].get<double>());
  EXPECT_GT(bytes, 0.5 * e["run_file_bytes_max"].get<double>());
#if !defined(__SANITIZE_ADDRESS__)
  // Under ASan the peak is its shadow memory and quarantine, not the run's (4× here).
  const double mem = e["memory_bytes"]["total"].get<double>();
  EXPECT_NEAR(mem, m.peak_rss, 0.3 * m.peak_rss) << "estimate " << mem << ", peak " << m.peak_rss;
#endif
}

// A bed large enough that its arrays are nearly half of the process: the formula, not the
// baseline, is what the comparison tests. Few snapshots: what stays resident of the written ones
// follows their compressed size, which a lattice at rest makes far smaller than the estimate's
// uncompressed bound (the `demo` figures in bench/RESULTS.md check that term on a moving bed).
TEST(RunEstimate, MemoryOfALargeGasBedMatchesThePeakRss) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine are most of the peak RSS "
                  "(318 MB against 140 MB estimated), so the estimate cannot be compared here";
#endif
  TempDir tmp;
  std::ofstream(tmp / "big.toml")
      << "[run]\nduration = 0.001\n[box]\nwidth = 0.3\nheight = 0.15\nthickness = 0.01\n"
         "[packing]\nmethod = \"lattice\"\nheight = 0.1\n[droplet]\nenabled = false\n"
         "[gas]\nmodel = \"vans\"\nU = 0.8\n[output]\nsnapshot_interval = 0.0005\n";
  const std::string cache = " --cache-dir " + (tmp / "cache").string();
  const auto j = check_json((tmp / "big.toml").string() + cache);
  const auto& e = j["estimate"];
  EXPECT_EQ(e["particles_from"], "lattice");
  EXPECT_EQ(e["snapshots"].get<long>(), 3);
  const Measured m =
      run_measured({"run", (tmp / "big.toml").string(), "-o", (tmp / "big.h5").string(),
                    "--cache-dir", (tmp / "cache").string()},
                   tmp / "run.log");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.err.find(std::to_string(e["particles"].get<long>()) + " particles"),
            std::string::npos)
      << m.err;
  const double mem = e["memory_bytes"]["total"].get<double>();
  const double base = e["memory_bytes"]["baseline"].get<double>();
  EXPECT_NEAR(mem, m.peak_rss, 0.3 * m.peak_rss) << "estimate " << mem << ", peak " << m.peak_rss;
  std::cout << "peak RSS " << m.peak_rss / 1e6 << " MB, estimate " << mem / 1e6 << " MB ("
            << base / 1e6 << " MB the process)\n";
  // The arrays alone (above the process's own size) within ±50 %.
  EXPECT_NEAR(mem - base, m.peak_rss - base, 0.5 * (m.peak_rss - base))
      << "arrays: estimate " << mem - base << ", measured " << m.peak_rss - base;
}

}  // namespace
}  // namespace gd::sim
