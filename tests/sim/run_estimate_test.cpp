// `sim check`'s estimate (sim/io/run_estimate.hpp) against what runs measure: the particle count
// and run file of the `ci` preset, its CPU time as the calibration's rates times the run's counts,
// and the peak resident memory of a 39,000-particle gas run (within ±30 %). No timing is
// compared with a measured run here: a wall-time comparison failed a fresh clone's `make test` on
// a busy machine, and a CPU-time one (within 2×) failed CI, whose calibration ran beside other
// tests. Those comparisons are bench/sim/run_estimate's.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <thread>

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
  double peak_rss = 0;     // bytes
  double cpu_seconds = 0;  // user + system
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
  m.cpu_seconds = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                  1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  std::ifstream in(log);
  m.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return m;
}

nlohmann::json check_json(const std::string& args) {
  const auto r =
      gd::test::run_command(gd::test::tool("sim").string() + " --threads 1 check " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// "sim: ci.h5: 968 particles, 30000 steps (t = 0.3 s), 16 snapshots, 1.2e+07 particle-steps/s"
double particles_run(const std::string& err) {
  const std::regex re(R"((\d+) particles, (\d+) steps)");
  std::smatch m;
  return std::regex_search(err, m, re) ? std::stod(m[1]) : -1;
}

TEST(RunEstimate, CiPresetCountsFileSizeAndCpuTime) {
  TempDir tmp;
  const fs::path ci = gd::test::source_dir() / "sim/scene/presets/ci.toml";
  // One thread: its CPU time is its work, where waiting threads would add their spinning.
  const std::string cache = " --cache-dir " + (tmp / "cache").string();
  const std::string sim1 = gd::test::tool("sim").string() + " --threads 1";
  // Before the packing exists: an estimate from the packing spec, and the first calibration.
  const auto before = check_json(ci.string() + cache);
  const auto& eb = before["estimate"];
  EXPECT_TRUE(eb["packing_to_prepare"].get<bool>());
  EXPECT_FALSE(eb["calibration"]["from_cache"].get<bool>());
  // Existing fields stay.
  for (const char* k : {"file", "box_m", "dt_s", "steps", "types", "gas", "droplet"})
    EXPECT_TRUE(before.contains(k)) << k;

  const auto prep = gd::test::run_command(sim1 + " prepare " + ci.string() + " -q -o " +
                                          (tmp / "pk.h5").string() + cache);
  ASSERT_EQ(prep.exit_code, 0) << prep.err;
  const std::string run_set = " --set run.duration=0.2";
  const auto j = check_json(ci.string() + cache + run_set);
  const auto& e = j["estimate"];
  // Cached per machine and threads, unless other work ran during the first (then it is not).
  EXPECT_EQ(e["calibration"]["from_cache"].get<bool>(), !eb["calibration"]["busy"].get<bool>());
  EXPECT_EQ(e["particles_from"], "cached packing");
  const double n = e["particles"].get<double>();
  // The spec's estimate was within its stated ±10 % of the count poured.
  EXPECT_NEAR(eb["particles"].get<double>(), n, 0.1 * n);
  EXPECT_EQ(e["gas_cell_count"].get<long>(), 4 * 6 * 2);
  EXPECT_EQ(e["steps"].get<long>(), 20000);
  EXPECT_EQ(e["snapshots"].get<long>(), 11);
  EXPECT_EQ(e["gas_couplings"].get<long>(), 2000);

  const Measured m =
      run_measured({"--threads", "1", "run", ci.string(), "-o", (tmp / "ci.h5").string(),
                    "--cache-dir", (tmp / "cache").string(), "--set", "run.duration=0.2"},
                   tmp / "run.log");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(particles_run(m.err), n) << m.err;
  EXPECT_EQ(e["calibration"]["threads"].get<int>(), 1);
  // The CPU time forecast is the calibration's rates times this run's counts (steps × (a + n b)
  // + couplings × (A + n B + cells C), times the threads). How close that comes to a measured
  // run depends on the machine and what else runs on it (a CI machine's calibration beside other
  // tests gave 2.1× its idle run), so the comparison with measured runs is bench/sim/run_estimate
  // and bench/RESULTS.md, not an assertion here.
  const auto& cal = e["calibration"];
  const double dem_step =
      cal["dem_s_per_step"].get<double>() + n * cal["dem_s_per_particle_step"].get<double>();
  const double gas_coupling =
      cal["gas_s_per_coupling"].get<double>() +
      n * cal["gas_s_per_particle_coupling"].get<double>() +
      e["gas_cell_count"].get<double>() * cal["gas_s_per_cell_coupling"].get<double>();
  const double wall =
      e["steps"].get<double>() * dem_step + e["gas_couplings"].get<double>() * gas_coupling;
  const double est = e["cpu_seconds"]["run"].get<double>();
  EXPECT_GT(cal["dem_s_per_particle_step"].get<double>(), 0);
  EXPECT_NEAR(e["wall_seconds"]["run"].get<double>(), wall, 1e-9 * wall);
  EXPECT_NEAR(est, wall * cal["threads"].get<double>(), 1e-9 * wall);
  std::printf("ci run: CPU time estimated %.2f s, measured %.2f s (not compared here)\n", est,
              m.cpu_seconds);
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

// A calibration taken while other work holds the cores says so, takes its rates from CPU time
// (so they stay near the idle ones) and is not cached as the machine's; the next idle one is.
TEST(RunEstimate, ABusyCalibrationSaysSoAndIsNotCached) {
  TempDir tmp;
  const fs::path ci = gd::test::source_dir() / "sim/scene/presets/ci.toml";
  const std::string cache = " --cache-dir " + (tmp / "cache").string();
  nlohmann::json busy;
  {
    // Twice as many spinning threads as cores: the calibration's one thread gets about a third
    // to a half of a core, whatever the core count.
    std::atomic<bool> stop{false};
    std::vector<std::thread> spin;
    for (unsigned k = 0; k < 2 * std::max(1u, std::thread::hardware_concurrency()); ++k)
      spin.emplace_back([&stop] {
        volatile double x = 1;
        while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
      });
    busy = check_json(ci.string() + cache);
    stop = true;
    for (auto& t : spin) t.join();
  }
  const auto& cb = busy["estimate"]["calibration"];
  EXPECT_TRUE(cb["busy"].get<bool>()) << cb.dump();
  EXPECT_LT(cb["cpu_share"].get<double>(), 0.8);
  EXPECT_EQ(cb["file"].get<std::string>(), "");
  // Not cached: the next check calibrates afresh (idle now), and that one is cached.
  const auto idle = check_json(ci.string() + cache);
  const auto& ci1 = idle["estimate"]["calibration"];
  EXPECT_FALSE(ci1["from_cache"].get<bool>());
  // How near the busy rate (from CPU time) comes to the idle one depends on the machine (cores
  // that share their caches or execution units slow the calibration's thread down even in CPU
  // time), so that is measured in bench/sim/run_estimate, not asserted here.
  if (!ci1["busy"].get<bool>()) {
    EXPECT_NE(ci1["file"].get<std::string>(), "");
  }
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
