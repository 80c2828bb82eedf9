// `sim sweep`: sweep files expanded and validated (the paper's Fig. 5 and Fig. 6 included), a 2x2
// sweep of the `ci` preset run locally two at a time, a job killed mid-run and the sweep rerun,
// the Slurm array script run by bash as one array task, and the errors.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "sim/scene/scenario.hpp"
#include "sim/sweep/slurm_script.hpp"
#include "sim/sweep/sweep_spec.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

namespace gd::sim::sweep {
namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

fs::path presets() {
  return gd::test::source_dir() / "sim" / "scene" / "presets";
}

// Prepared packings are kept between runs of the suite (they are keyed by every parameter of
// the preparation, as a user's cache is), so only a first run pays the `ci` preset's pours; one
// folder per test, so tests that ctest runs at once never prepare the same packing together.
std::string cache_env() {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return "GD_CACHE_DIR=" +
         (gd::test::tool("sim").parent_path().parent_path() / "test-cache" / "sweep" / test)
             .string();
}

std::string sim_cmd() {
  return cache_env() + " " + gd::test::tool("sim").string();
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// The `ci` preset cut short: 0.005 s (500 steps) after its packing, a snapshot every 1 ms.
const char* kShort =
    "[set]\nrun.duration = 0.005\noutput.snapshot_interval = 0.001\n"
    "output.checkpoint_interval = 0.002\n";

Spec spec_of(const std::string& text, const fs::path& dir) {
  write(dir / "sweep.toml", text);
  return load_spec(dir / "sweep.toml", presets());
}

// The error load_spec throws for `text`, or "" when it throws none.
std::string spec_error(const std::string& text, const fs::path& dir) {
  try {
    (void)spec_of(text, dir);
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(SweepSpec, GridTimesRepetitionsWithSeedsAndCompleteScenarios) {
  TempDir tmp;
  const Spec s = spec_of(std::string("base = \"ci\"\nrepetitions = 2\nseed = 7\n") + kShort +
                             "[grid]\ngas.U_over_Umf = [0.9, 1.0]\nvibration.frequency = [10, "
                             "12.5, 15]\n",
                         tmp.path());
  ASSERT_EQ(s.jobs.size(), 12u);
  std::set<std::string> names;
  std::map<std::pair<double, double>, std::set<std::uint64_t>> seeds_of_point;
  for (const Job& j : s.jobs) {
    names.insert(j.name);
    // The job's scenario alone gives back what the sweep asked for.
    const Scenario sc = parse_scenario(j.scenario, j.name);
    EXPECT_EQ(sc.seed, j.seed);
    EXPECT_DOUBLE_EQ(sc.duration, 0.005);
    EXPECT_DOUBLE_EQ(sc.output.snapshot_every * sc.dt, 0.001);
    seeds_of_point[{sc.gas.U_over_Umf, sc.vibration.frequency}].insert(sc.seed);
    EXPECT_EQ(j.overrides.back(), "run.seed=" + std::to_string(j.seed));
  }
  EXPECT_EQ(names.size(), 12u);
  EXPECT_EQ(s.jobs.front().name, "U_over_Umf-0.9_frequency-10_r1");
  EXPECT_EQ(s.jobs.back().name, "U_over_Umf-1.0_frequency-15_r2");
  // Every grid point, each with the repetitions' seeds 7 and 8.
  ASSERT_EQ(seeds_of_point.size(), 6u);
  for (const auto& [point, seeds] : seeds_of_point)
    EXPECT_EQ(seeds, (std::set<std::uint64_t>{7, 8}));

  const Spec p = spec_of(
      "base = \"ci\"\nrepetitions = 2\nseeds = \"per_job\"\n[grid]\n"
      "gas.U_over_Umf = [0.9, 1.0]\n",
      tmp.path());
  std::set<std::uint64_t> all;
  for (const Job& j : p.jobs) all.insert(j.seed);
  EXPECT_EQ(all, (std::set<std::uint64_t>{1, 2, 3, 4}));
  EXPECT_NE(p.hash, s.hash);
}

TEST(SweepSpec, CasesWithTheirOwnBasesAndRelativePaths) {
  TempDir tmp;
  fs::create_directory(tmp / "mine");
  write(tmp / "mine" / "bed.toml", read(presets() / "ci.toml") + "\n");
  const Spec s = spec_of(
      "repetitions = 1\n[[cases]]\nname = \"preset\"\nbase = \"ci\"\ngas.U_over_Umf = 0.8\n"
      "[[cases]]\nbase = \"mine/bed.toml\"\ntypes.droplet.density = 5000\n",
      tmp.path());
  ASSERT_EQ(s.jobs.size(), 2u);
  EXPECT_EQ(s.jobs[0].name, "preset_r1");
  EXPECT_EQ(s.jobs[1].name, "case2_r1");
  EXPECT_EQ(fs::canonical(s.jobs[1].base_file), fs::canonical(tmp / "mine" / "bed.toml"));
  EXPECT_DOUBLE_EQ(parse_scenario(s.jobs[0].scenario, "a").gas.U_over_Umf, 0.8);
  EXPECT_DOUBLE_EQ(parse_scenario(s.jobs[1].scenario, "b").types[1].density, 5000);
}

TEST(SweepSpec, ErrorsNameTheSweepFileAndTheKey) {
  TempDir tmp;
  const std::string f = (tmp / "sweep.toml").string();
  EXPECT_EQ(spec_error("base = \"ci\"\n[grid]\ngas.U_ovr_Umf = [0.9]\n", tmp.path())
                .rfind(f + ": gas.U_ovr_Umf: unknown key (did you mean 'U_over_Umf'?)", 0),
            0u);
  EXPECT_EQ(spec_error("base = \"ci\"\n[grid]\ngas.U_over_Umf = [0.9, -1]\n", tmp.path()),
            f + ": gas.U_over_Umf: must be > 0 (grid value -1)");
  EXPECT_EQ(spec_error("base = \"ci\"\n[[cases]]\nname = \"a\"\n[[cases]]\n"
                       "vibration.amplitude = -1\n",
                       tmp.path()),
            f + ": case 2: vibration.amplitude: must be >= 0");
  EXPECT_EQ(spec_error("base = \"ci\"\nrepetitons = 2\n", tmp.path())
                .rfind(f + ": repetitons: unknown key", 0),
            0u);
  EXPECT_EQ(spec_error("base = \"ci\"\n[set]\nrun.seed = 3\n", tmp.path())
                .rfind(f + ": set: run.seed:", 0),
            0u);
  EXPECT_EQ(spec_error("base = \"ci\"\n[grid]\nrun.duration = 0.1\n", tmp.path()),
            f + ": grid.run.duration: expected a non-empty list of values");
  EXPECT_EQ(spec_error("base = \"cii\"\n", tmp.path()).rfind(f + ": base: no preset 'cii'", 0), 0u);
  EXPECT_EQ(spec_error("repetitions = 0\nbase = \"ci\"\n", tmp.path()),
            f + ": repetitions: must be >= 1");
}

// The paper's campaigns: they expand into their jobs and every job validates (nothing is run).
TEST(SweepSpec, PaperFig5AndFig6SweepFiles) {
  const fs::path dir = gd::test::source_dir() / "sim" / "scene" / "sweeps";
  const Spec f5 = load_spec(dir / "fig5.toml", presets());
  ASSERT_EQ(f5.jobs.size(), 18u);
  std::map<std::string, std::set<std::uint64_t>> f5_seeds;
  for (const Job& j : f5.jobs) f5_seeds[j.base].insert(j.seed);
  EXPECT_EQ(f5_seeds.size(), 6u);
  for (const char* b : {"fig5a", "fig5b", "fig5c", "fig5d", "fig5e", "fig5f"})
    EXPECT_EQ(f5_seeds[b], (std::set<std::uint64_t>{1, 2, 3})) << b;
  // The cases keep their presets' physics: (e) has the 1.55 size ratio.
  const Scenario e = parse_scenario(f5.jobs[12].scenario, f5.jobs[12].name);
  EXPECT_EQ(f5.jobs[12].name, "e_r1");
  EXPECT_NEAR(e.types[1].diameter / e.types[0].diameter, 1.55, 1e-3);
  EXPECT_DOUBLE_EQ(e.duration, 15.0);

  const Spec f6 = load_spec(dir / "fig6.toml", presets());
  ASSERT_EQ(f6.jobs.size(), 15u);
  std::set<double> sizes;
  for (const Job& j : f6.jobs) sizes.insert(parse_scenario(j.scenario, j.name).droplet.size);
  EXPECT_EQ(sizes, (std::set<double>{0.01, 0.02, 0.03, 0.04, 0.05}));
}

nlohmann::json manifest(const fs::path& dir) {
  return nlohmann::json::parse(read(dir / "manifest.json"));
}

// The seed a finished job really ran with: the scenario stored in its run.h5.
std::uint64_t run_seed(const fs::path& run) {
  const H5Reader r(run);
  return parse_scenario(r.string_attribute("/", "scenario"), run.string()).seed;
}

TEST(SweepCli, TwoByTwoRunsLocallyTwoAtATime) {
  TempDir tmp;
  write(tmp / "sweep.toml", std::string("base = \"ci\"\nrepetitions = 2\n") + kShort +
                                "[[cases]]\nname = \"slow\"\ngas.U_over_Umf = 0.9\n"
                                "[[cases]]\nname = \"fast\"\ngas.U_over_Umf = 1.0\n");
  const std::string dir = (tmp / "out").string();
  const auto r = gd::test::run_command(sim_cmd() + " sweep " + (tmp / "sweep.toml").string() +
                                       " -o " + dir + " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 at a time with 1 thread(s) each"), std::string::npos) << r.err;
  const auto m = manifest(dir);
  ASSERT_EQ(m["jobs"].size(), 4u);
  std::map<std::string, std::set<std::uint64_t>> seeds;
  for (const auto& j : m["jobs"]) {
    const fs::path run = fs::path(dir) / j["output"].get<std::string>();
    ASSERT_TRUE(fs::is_regular_file(run)) << run;
    EXPECT_EQ(run_seed(run), j["seed"].get<std::uint64_t>());
    const std::string name = j["name"];
    seeds[name.substr(0, name.find('_'))].insert(j["seed"].get<std::uint64_t>());
    // The scenario is complete: `sim check` takes it alone.
    EXPECT_EQ(
        gd::test::run_command(sim_cmd() + " check " + dir + "/" + j["scenario"].get<std::string>())
            .exit_code,
        0);
  }
  EXPECT_EQ(seeds["slow"].size(), 2u);
  EXPECT_EQ(seeds["fast"].size(), 2u);
  const auto st = gd::test::run_command(sim_cmd() + " sweep --status " + dir);
  EXPECT_EQ(st.exit_code, 0);
  EXPECT_NE(st.out.find("4 jobs: 4 done, 0 running, 0 interrupted, 0 pending, 0 failed"),
            std::string::npos)
      << st.out;
  EXPECT_FALSE(gd::test::has_partials(dir));
  // Run again: nothing to do.
  const auto again = gd::test::run_command(sim_cmd() + " sweep " + (tmp / "sweep.toml").string() +
                                           " -o " + dir + " --jobs 2");
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_NE(again.err.find("4 done already, 0 to run"), std::string::npos) << again.err;
}

pid_t spawn_shell(const std::string& cmd, const fs::path& log) {
  const std::string line = "exec env " + cmd + " > " + log.string() + " 2>&1";
  std::vector<std::string> args = {"/bin/sh", "-c", line};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  return posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), environ) == 0 ? pid : -1;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// How long a test waits for a sweep's job to get mid-run: only a bound on a hang. A build
// folder's first run pours the ci packing first (18 s in Release, over 60 s under ASan with
// another test beside it, which made a 60 s wait fail in `make test-sanitize`).
constexpr double kMidRunWait = 300;

// Starts the sweep `cmd` in the background (output to `log`) and waits until its job r1 has
// written its second checkpoint, so that it is mid-run; returns the sweep's pid, or -1 when it
// did not start or r1 got no further within `seconds`.
pid_t sweep_until_r1_mid_run(const std::string& cmd, const fs::path& dir, const fs::path& log,
                             double seconds) {
  const pid_t pid = spawn_shell(cmd, log);
  if (pid <= 0) return -1;
  return gd::test::wait_for_file(dir / "jobs" / "r1" / "run.h5.parts" / "checkpoint-000002.h5",
                                 seconds)
             ? pid
             : -1;
}

TEST(SweepCli, SurvivesAKilledJobAndDoesNotRerunFinishedOnes) {
  TempDir tmp;
  // Long enough (0.1 s, 10,000 steps: seconds) to be killed after a few checkpoints.
  write(tmp / "sweep.toml",
        "base = \"ci\"\nrepetitions = 2\n[set]\nrun.duration = 0.1\n"
        "output.snapshot_interval = 0.01\noutput.checkpoint_interval = 0.01\n");
  const fs::path dir = tmp / "out";
  const std::string cmd =
      sim_cmd() + " sweep " + (tmp / "sweep.toml").string() + " -o " + dir.string() + " --jobs 2";
  // At the second checkpoint of r1 (t = 0.01 s) r1 is mid-run: SIGKILL its `sim run`.
  const pid_t sweep = sweep_until_r1_mid_run(cmd, dir, tmp / "first.log", kMidRunWait);
  ASSERT_GT(sweep, 0) << read(tmp / "first.log");
  const fs::path parts = dir / "jobs" / "r1" / "run.h5.parts";
  pid_t child = 0;
  std::ifstream(parts / "lock") >> child;
  ASSERT_GT(child, 0);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  EXPECT_EQ(wait_exit(sweep), 1);
  const std::string first = read(tmp / "first.log");
  EXPECT_NE(first.find("r1 failed (killed by signal 9)"), std::string::npos) << first;
  EXPECT_NE(first.find("1 of 2 jobs failed: r1"), std::string::npos) << first;
  const fs::path r2 = dir / "jobs" / "r2" / "run.h5";
  ASSERT_TRUE(fs::is_regular_file(r2)) << first;
  const auto st = gd::test::run_command(sim_cmd() + " sweep --status " + dir.string());
  EXPECT_NE(st.out.find("failed: killed by signal 9 (resumable from t = "), std::string::npos)
      << st.out;
  const auto mtime = fs::last_write_time(r2);

  // The same command again: r1 resumes from its checkpoint, r2 is left alone.
  const auto again = gd::test::run_command(cmd);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("1 done already, 1 to run"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("resuming r1 from t = 0.0"), std::string::npos) << again.err;
  EXPECT_EQ(fs::last_write_time(r2), mtime);
  EXPECT_TRUE(fs::is_regular_file(dir / "jobs" / "r1" / "run.h5"));
  EXPECT_FALSE(fs::exists(dir / "jobs" / "r1" / "failed"));
  EXPECT_FALSE(fs::exists(parts));
  const std::string log = read(dir / "jobs" / "r1" / "log.txt");
  EXPECT_NE(log.find("run --resume run.h5"), std::string::npos) << log;
  const H5Reader r1(dir / "jobs" / "r1" / "run.h5");
  EXPECT_DOUBLE_EQ(r1.number_attribute("/", "time"), 0.1);

  // The whole sweep SIGKILLed mid-run: its children get SIGTERM (PR_SET_PDEATHSIG) and
  // checkpoint; the same command again resumes both.
  const fs::path dir2 = tmp / "out2";
  const std::string cmd2 =
      sim_cmd() + " sweep " + (tmp / "sweep.toml").string() + " -o " + dir2.string() + " --jobs 2";
  const pid_t sweep2 = sweep_until_r1_mid_run(cmd2, dir2, tmp / "second.log", kMidRunWait);
  ASSERT_GT(sweep2, 0) << read(tmp / "second.log");
  ASSERT_EQ(kill(sweep2, SIGKILL), 0);
  EXPECT_EQ(wait_exit(sweep2), 128 + SIGKILL);
  const auto third = gd::test::run_command(cmd2);
  ASSERT_EQ(third.exit_code, 0) << third.err;
  for (const char* job : {"r1", "r2"}) {
    const std::string jlog = read(dir2 / "jobs" / job / "log.txt");
    EXPECT_NE(jlog.find("stopped by signal 15"), std::string::npos) << jlog;
    EXPECT_NE(jlog.find("run --resume run.h5"), std::string::npos) << jlog;
    EXPECT_TRUE(fs::is_regular_file(dir2 / "jobs" / job / "run.h5")) << job;
  }
}

TEST(SweepCli, SlurmArrayScriptRunsOneTaskUnderBash) {
  TempDir tmp;
  write(tmp / "sweep.toml", std::string("base = \"ci\"\nname = \"ci-2x2\"\nrepetitions = 2\n") +
                                kShort + "[grid]\ngas.U_over_Umf = [0.9, 1.0]\n");
  const fs::path dir = tmp / "out";
  const auto r =
      gd::test::run_command(sim_cmd() + " --threads 1 sweep " + (tmp / "sweep.toml").string() +
                            " -o " + dir.string() + " --slurm --jobs 3 --time 0:30:00");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string script = read(dir / "sweep.slurm");
  std::map<std::string, std::string> sbatch;
  std::string exec_line;
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#SBATCH --", 0) == 0) {
      const auto eq = line.find('=');
      sbatch[line.substr(10, eq - 10)] = line.substr(eq + 1);
    }
    if (line.rfind("exec ", 0) == 0) exec_line = line;
  }
  EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_EQ(sbatch["array"], "0-3%3");
  EXPECT_EQ(sbatch["cpus-per-task"], "1");
  EXPECT_EQ(sbatch["time"], "0:30:00");
  EXPECT_EQ(sbatch["job-name"], "ci-2x2");
  EXPECT_EQ(sbatch["output"], (fs::absolute(dir) / "slurm" / "%x_%A_%a.out").string());
  EXPECT_TRUE(fs::is_directory(dir / "slurm"));
  EXPECT_NE(exec_line.find("sweep --run-job '" + fs::absolute(dir).string() + "'"),
            std::string::npos)
      << exec_line;
  EXPECT_NE(exec_line.find("${SLURM_ARRAY_TASK_ID"), std::string::npos);
  // Nothing ran.
  for (const auto& e : fs::directory_iterator(dir / "jobs"))
    EXPECT_FALSE(fs::exists(e.path() / "run.h5")) << e.path();

  // Array tasks 0 and 2 as Slurm would start them, at once. They share their packing (same bed,
  // same seed): one prepares it while the other waits for it (sim sweep --run-job).
  const std::string script_path = (dir / "sweep.slurm").string();
  const pid_t t0 = spawn_shell("SLURM_ARRAY_TASK_ID=0 " + cache_env() + " bash " + script_path,
                               tmp / "task0.log");
  const pid_t t2 = spawn_shell("SLURM_ARRAY_TASK_ID=2 " + cache_env() + " bash " + script_path,
                               tmp / "task2.log");
  ASSERT_GT(t0, 0);
  ASSERT_GT(t2, 0);
  EXPECT_EQ(wait_exit(t0), 0) << read(tmp / "task0.log");
  EXPECT_EQ(wait_exit(t2), 0) << read(tmp / "task2.log");
  const auto m = manifest(dir);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_EQ(fs::exists(dir / m["jobs"][k]["output"].get<std::string>()), k == 0 || k == 2) << k;
  const auto st = gd::test::run_command(sim_cmd() + " sweep --status " + dir.string());
  EXPECT_NE(st.out.find("4 jobs: 2 done, 0 running, 0 interrupted, 2 pending, 0 failed"),
            std::string::npos)
      << st.out;
  // The task again: done, nothing rerun.
  const auto mtime = fs::last_write_time(dir / m["jobs"][2]["output"].get<std::string>());
  EXPECT_EQ(gd::test::run_command("SLURM_ARRAY_TASK_ID=2 bash " + (dir / "sweep.slurm").string())
                .exit_code,
            0);
  EXPECT_EQ(fs::last_write_time(dir / m["jobs"][2]["output"].get<std::string>()), mtime);
  EXPECT_NE(gd::test::run_command("bash " + (dir / "sweep.slurm").string()).exit_code, 0);
}

std::string launcher(int np) {
  std::string w;
  for (const auto& a : gd::test::mpirun_args(np)) w += (w.empty() ? "" : " ") + a;
  return w;
}

// Each job under `--launcher "mpirun -np 2"`: the same bits as the plain binary's job (the
// decomposition changes no result, docs/parallel.md); a stop reaches mpirun as SIGUSR1, the
// ranks checkpoint, and the same command resumes the job over the ranks.
TEST(SweepCli, JobsRunUnderAnMpiLauncherAndResume) {
  TempDir tmp;
  write(tmp / "short.toml", std::string("base = \"ci\"\n") + kShort);
  const auto plain = gd::test::run_command(sim_cmd() + " sweep " + (tmp / "short.toml").string() +
                                           " -o " + (tmp / "plain").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto mpi =
      gd::test::run_command(sim_cmd() + " sweep " + (tmp / "short.toml").string() + " -o " +
                            (tmp / "mpi").string() + " --launcher '" + launcher(2) + "'");
  ASSERT_EQ(mpi.exit_code, 0) << mpi.err;
  const std::string log = read(tmp / "mpi" / "jobs" / "r1" / "log.txt");
  EXPECT_NE(log.find("== sim sweep "), std::string::npos) << log;
  EXPECT_NE(log.find(": mpirun "), std::string::npos) << log;
  const H5Reader a(tmp / "plain" / "jobs" / "r1" / "run.h5"),
      b(tmp / "mpi" / "jobs" / "r1" / "run.h5");
  for (const char* d : {"/snapshots/000005/x", "/snapshots/000005/v"})
    EXPECT_EQ(a.read<float>(d), b.read<float>(d)) << d;

  // Stopped mid-run and continued.
  write(tmp / "long.toml",
        "base = \"ci\"\n[set]\nrun.duration = 0.1\n"
        "output.snapshot_interval = 0.01\noutput.checkpoint_interval = 0.01\n");
  const fs::path dir = tmp / "long";
  const std::string cmd = sim_cmd() + " sweep " + (tmp / "long.toml").string() + " -o " +
                          dir.string() + " --launcher '" + launcher(2) + "'";
  const pid_t sweep = sweep_until_r1_mid_run(cmd, dir, tmp / "first.log", kMidRunWait);
  ASSERT_GT(sweep, 0) << read(tmp / "first.log");
  ASSERT_EQ(kill(sweep, SIGTERM), 0);
  EXPECT_EQ(wait_exit(sweep), 128 + SIGTERM) << read(tmp / "first.log");
  const auto st = gd::test::run_command(sim_cmd() + " sweep --status " + dir.string());
  EXPECT_NE(st.out.find("interrupted at t = "), std::string::npos) << st.out;
  const auto again = gd::test::run_command(cmd);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("resuming r1 from t = 0.0"), std::string::npos) << again.err;
  const H5Reader r(dir / "jobs" / "r1" / "run.h5");
  EXPECT_DOUBLE_EQ(r.number_attribute("/", "time"), 0.1);
  const std::string jlog = read(dir / "jobs" / "r1" / "log.txt");
  EXPECT_NE(jlog.find("stopped by signal 10"), std::string::npos) << jlog;

  // A launcher that is not there is refused before anything is written.
  const auto bad =
      gd::test::run_command(sim_cmd() + " sweep " + (tmp / "short.toml").string() + " -o " +
                            (tmp / "bad").string() + " --launcher 'no-such-mpirun -np 2'");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--launcher: no-such-mpirun: no such program"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(tmp / "bad"));

  // The Slurm script passes the launcher and asks for the ranks.
  const auto sl =
      gd::test::run_command(sim_cmd() + " sweep " + (tmp / "short.toml").string() + " -o " +
                            (tmp / "slurm").string() + " --slurm --ntasks 4 --launcher srun");
  if (sl.exit_code != 0 && sl.err.find("srun: no such program") != std::string::npos) {
    // No Slurm here: the script is checked with mpirun standing in for srun.
    const auto sl2 =
        gd::test::run_command(sim_cmd() + " sweep " + (tmp / "short.toml").string() + " -o " +
                              (tmp / "slurm").string() + " --slurm --ntasks 4 --launcher mpirun");
    ASSERT_EQ(sl2.exit_code, 0) << sl2.err;
  } else {
    ASSERT_EQ(sl.exit_code, 0) << sl.err;
  }
  const std::string script = read(tmp / "slurm" / "sweep.slurm");
  EXPECT_NE(script.find("#SBATCH --ntasks=4\n"), std::string::npos) << script;
  EXPECT_TRUE(script.find("--launcher 'srun'") != std::string::npos ||
              script.find("--launcher 'mpirun'") != std::string::npos)
      << script;
}

TEST(SweepCli, BadKeysBadValuesAndForeignFoldersAreRefused) {
  TempDir tmp;
  const std::string sweep = (tmp / "sweep.toml").string();
  const std::string out = (tmp / "out").string();
  write(tmp / "sweep.toml", "base = \"ci\"\n[grid]\ngas.U_ovr_Umf = [0.9, 1.0]\n");
  auto r = gd::test::run_command(sim_cmd() + " sweep " + sweep + " -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sim: error: " + sweep + ": gas.U_ovr_Umf: unknown key"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  write(tmp / "sweep.toml", "base = \"ci\"\n[[cases]]\n[[cases]]\ngas.dt = 2.5e-5\n");
  r = gd::test::run_command(sim_cmd() + " sweep " + sweep + " -o " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(sweep + ": case 2: gas.dt: 2.5e-05 s is not a whole number of DEM steps"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(gd::test::list_files(tmp.path()), std::vector<std::string>{"sweep.toml"});

  // A folder that holds someone's files.
  write(tmp / "sweep.toml", std::string("base = \"ci\"\n") + kShort);
  fs::create_directory(out);
  write(tmp / "out" / "notes.txt", "mine");
  r = gd::test::run_command(sim_cmd() + " sweep " + sweep + " -o " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(out + ": folder exists and holds files that granudrop did not write"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(gd::test::list_files(out), std::vector<std::string>{"notes.txt"});
  EXPECT_EQ(read(tmp / "out" / "notes.txt"), "mine");

  // An earlier sweep's folder given another sweep file; --status of a folder that is none.
  const std::string other = (tmp / "other").string();
  r = gd::test::run_command(sim_cmd() + " sweep " + sweep + " -o " + other + " --slurm");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  write(tmp / "sweep2.toml", std::string("base = \"ci\"\nrepetitions = 2\n") + kShort);
  r = gd::test::run_command(sim_cmd() + " sweep " + (tmp / "sweep2.toml").string() + " -o " +
                            other + " --slurm");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds the sweep of another sweep file"), std::string::npos) << r.err;
  r = gd::test::run_command(sim_cmd() + " sweep --status " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not a sweep folder"), std::string::npos) << r.err;
  EXPECT_EQ(
      gd::test::run_command(sim_cmd() + " sweep " + sweep + " -o " + other + " --slurm --time 1:0x")
          .exit_code,
      2);
}

}  // namespace
}  // namespace gd::sim::sweep
