// `sim` as a user runs it: runs, errors, determinism, checkpoints and resumption after SIGKILL
// or SIGINT, the packing cache.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmath>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "core/h5_file.hpp"
#include "sim/io/snapshot.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

namespace gd::sim {
namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

std::string sim_tool() {
  return gd::test::tool("sim").string();
}

// A jittered lattice of ~1000 bulk particles falling into a 30 mm wide box that vibrates;
// 0.12 s (12,000 steps, a few seconds of wall time), checkpoints every 0.01 s.
void write_scenario(const fs::path& p, const std::string& extra = "") {
  std::ofstream f(p);
  f << "[run]\nduration = 0.12\n"
       "[box]\nwidth = 0.030\nheight = 0.05\nthickness = 0.006\n"
       "[vibration]\namplitude = 0.001\nfrequency = 20\n"
       "[packing]\nmethod = \"lattice\"\nheight = 0.030\n"
       "[output]\nsnapshot_interval = 0.01\ncheckpoint_interval = 0.01\n"
    << extra;
}

std::string run_cmd(const std::string& args) {
  return sim_tool() + " " + args;
}

// Every snapshot array of two run files, compared bit for bit.
void expect_same_snapshots(const fs::path& a, const fs::path& b) {
  const RunReader ra(a), rb(b);
  ASSERT_EQ(ra.snapshots(), rb.snapshots());
  ASSERT_GT(ra.snapshots(), 1u);
  for (std::size_t k = 0; k < ra.snapshots(); ++k) {
    EXPECT_EQ(ra.time(k), rb.time(k));
    for (const char* name : {"x", "v", "omega", "fn"})
      EXPECT_EQ(ra.array(k, name), rb.array(k, name)) << name << " of snapshot " << k;
    EXPECT_EQ(ra.coordination(k), rb.coordination(k)) << "snapshot " << k;
  }
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Starts `sim run SCENARIO -q -o OUT`, waits for its segment `segment` and kills it (SIGKILL):
// whether it was killed mid-run (and not finished before the kill).
bool killed_mid_run(const fs::path& scenario, const fs::path& out, int segment,
                    const fs::path& log) {
  const pid_t pid = spawn({sim_tool(), "run", scenario.string(), "-q", "-o", out.string()}, log);
  if (pid <= 0) return false;
  char name[32];
  std::snprintf(name, sizeof name, "segment-%06d.h5", segment);
  const bool seen = gd::test::wait_for_file(fs::path(out.string() + ".parts") / name);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return seen && WIFSIGNALED(status);
}

TEST(SimCli, HelpVersionAndUsage) {
  const auto help = gd::test::run_command(run_cmd("--help"));
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("sim run"), std::string::npos);
  EXPECT_NE(gd::test::run_command(run_cmd("--version")).out.find("granudrop"), std::string::npos);
  EXPECT_EQ(gd::test::run_command(run_cmd("")).exit_code, 2);
  EXPECT_EQ(gd::test::run_command(run_cmd("run")).exit_code, 2);
  EXPECT_EQ(gd::test::run_command(run_cmd("run --bogus")).exit_code, 2);
}

TEST(SimCli, BadScenarioNamesTheKeyAndLeavesNothing) {
  TempDir tmp;
  write_scenario(tmp / "s.toml", "[types.bulk]\ndiameter = -0.0017\n");
  const auto r = gd::test::run_command(
      run_cmd("run " + (tmp / "s.toml").string() + " -o " + (tmp / "run.h5").string() + " -q"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(
      r.err.find("sim: error: " + (tmp / "s.toml").string() + ": types.bulk.diameter: must be > 0"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(gd::test::list_files(tmp.path()), std::vector<std::string>{"s.toml"});
  write_scenario(tmp / "t.toml");
  // A missing output folder is named before any time goes into the packing.
  const auto f = gd::test::run_command(
      run_cmd("run " + (tmp / "t.toml").string() + " -q -o " + (tmp / "no" / "run.h5").string()));
  EXPECT_EQ(f.exit_code, 1);
  EXPECT_NE(f.err.find("no such folder"), std::string::npos) << f.err;
  EXPECT_EQ(gd::test::list_files(tmp.path()), (std::vector<std::string>{"s.toml", "t.toml"}));
  const auto c =
      gd::test::run_command(run_cmd("check " + (tmp / "t.toml").string() + " --set run.dt=1e-4"));
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("run.dt:"), std::string::npos);
}

// A run whose values leave the deterministic sums' range says it diverged and names the run
// file, at setup and during the stepping (it said "gas: drag sum: a sum out of range").
TEST(SimCli, ADivergedRunSaysSoAndNamesTheRun) {
  const std::string ci = (gd::test::source_dir() / "sim/scene/presets/ci.toml").string();
  for (const char* u : {"30", "300"}) {
    SCOPED_TRACE(u);
    TempDir tmp;
    const auto r =
        gd::test::run_command(run_cmd("run " + ci + " -q -o " + (tmp / "r.h5").string() +
                                      " --set run.duration=0.05 --set gas.U_over_Umf=" + u +
                                      " --cache-dir " + (tmp / "c").string()));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("sim: error: " + (tmp / "r.h5").string() + ": the run diverged ("),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("--resume"), std::string::npos) << "a resumption diverges again";
    EXPECT_FALSE(fs::exists(tmp / "r.h5"));
  }
}

// A preset's name is accepted wherever a scenario file is, in sim's spelling and validate's;
// an unknown name says where the names are.
TEST(SimCli, APresetNameWorksWhereAScenarioFileDoes) {
  TempDir tmp;
  for (const char* name : {"ci", "fig4_mu03", "fig4-mu0.3", "FIG5A", "demo.toml"}) {
    const auto r = gd::test::run_command("cd " + tmp.path().string() + " && " +
                                         run_cmd(std::string("check -q --no-estimate ") + name));
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("/presets/"), std::string::npos) << name << ": " << r.out;
  }
  const auto bad = gd::test::run_command("cd " + tmp.path().string() + " && " +
                                         run_cmd("check -q --no-estimate fig9"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("fig9: no such scenario file"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("sim presets"), std::string::npos) << bad.err;
  // A file of that name in the current folder is the user's scenario, not the preset.
  write_scenario(tmp / "ci");
  const auto own = gd::test::run_command("cd " + tmp.path().string() + " && " +
                                         run_cmd("check -q --no-estimate ci"));
  EXPECT_EQ(own.exit_code, 0) << own.err;
  EXPECT_NE(own.out.find("\"file\": \"ci\""), std::string::npos) << own.out;
}

// `sim umf` sets U itself: a scenario written for it needs no gas.U or gas.U_over_Umf.
TEST(SimCli, UmfNeedsNoGasVelocityInItsScenario) {
  TempDir tmp;
  std::ofstream(tmp / "s.toml") << "[run]\nduration = 0.1\n"
                                   "[box]\nwidth = 0.030\nheight = 0.05\nthickness = 0.010\n"
                                   "[packing]\nmethod = \"lattice\"\nheight = 0.030\n"
                                   "[gas]\nmodel = \"vans\"\ncell_size = 0.005\ndt = 1e-4\n";
  const auto r = gd::test::run_command(run_cmd("umf " + (tmp / "s.toml").string() + " -q -o " +
                                               (tmp / "u.csv").string() +
                                               " --points 3 --relax 0.01 --no-cache"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "u.csv"));
  // `sim run` still needs it.
  const auto run = gd::test::run_command(
      run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + (tmp / "r.h5").string()));
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("gas.U: required"), std::string::npos) << run.err;
}

TEST(SimCli, RunWritesSnapshotsXdmfAndProvenance) {
  TempDir tmp;
  write_scenario(tmp / "s.toml", "[output.more]\n");  // an unknown table is rejected...
  EXPECT_EQ(gd::test::run_command(
                run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + (tmp / "run.h5").string()))
                .exit_code,
            1);
  write_scenario(tmp / "s.toml", "[output]\ncontacts = true\n");  // ...a duplicate table too
  EXPECT_EQ(gd::test::run_command(
                run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + (tmp / "run.h5").string()))
                .exit_code,
            1);
  write_scenario(tmp / "s.toml");
  // What a run killed before its step-0 checkpoint leaves: nothing to resume, so not in the way.
  fs::create_directory(tmp / "run.h5.parts");
  const auto r = gd::test::run_command(run_cmd("run " + (tmp / "s.toml").string() + " -q -o " +
                                               (tmp / "run.h5").string() +
                                               " --set output.contacts=true --set run.duration=0.05"
                                               " --set vibration.amplitude=0"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(gd::test::list_files(tmp.path()),
            (std::vector<std::string>{"run.h5", "run.xdmf", "s.toml"}));
  const RunReader run(tmp / "run.h5");
  EXPECT_EQ(run.snapshots(), 6u);  // t = 0, 0.01, ..., 0.05
  EXPECT_NEAR(run.time(5), 0.05, 1e-12);
  EXPECT_EQ(run.step(5), 5000);
  const std::size_t n = run.particles();
  EXPECT_GT(n, 500u);
  EXPECT_EQ(run.array(5, "x").size(), 3 * n);
  // The types behind particles/type, and each particle's mass from its type's density.
  ASSERT_EQ(run.types().size(), 2u);
  EXPECT_EQ(run.types()[0].name, "bulk");
  EXPECT_EQ(run.types()[1].name, "droplet");
  const auto mass = run.h5().read<double>("particles/mass");
  ASSERT_EQ(mass.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& ty = run.types()[static_cast<std::size_t>(run.type()[i])];
    EXPECT_NEAR(2 * run.radius()[i], ty.diameter, 1e-12);
    EXPECT_NEAR(mass[i], ty.density * 4.0 / 3.0 * M_PI * std::pow(run.radius()[i], 3),
                1e-12 * mass[i]);
  }
  EXPECT_EQ(run.h5().string_attribute("/", gd::kAttrTool), "sim");
  EXPECT_NE(run.scenario().find("duration = 0.12"), std::string::npos);
  EXPECT_EQ(run.scenario_overrides(),
            (std::vector<std::string>{"output.contacts=true", "run.duration=0.05",
                                      "vibration.amplitude=0"}));
  EXPECT_NE(run.h5().string_attribute("/", gd::kAttrCommand).find("run.duration=0.05"),
            std::string::npos);
  EXPECT_EQ(run.h5().string_attribute("snapshots/000001/x", "units"), "m");
  EXPECT_EQ(run.h5().number_attribute("snapshots/000005", "container_velocity"), 0.0);
  // Contacts with their normal forces; particle–wall contacts name the wall as −1 − index.
  const auto pairs = run.h5().read<std::int32_t>("snapshots/000005/contacts/pairs");
  const auto fn = run.h5().read<float>("snapshots/000005/contacts/fn");
  ASSERT_EQ(pairs.size(), 2 * fn.size());
  EXPECT_GT(fn.size(), n);
  // Σ over contacts of F_n equals Σ over particles of the per-particle sums / 2 (+ walls).
  const auto coord = run.coordination(5);
  long pp = 0;
  for (std::size_t c = 0; c < fn.size(); ++c) pp += pairs[2 * c + 1] >= 0;
  long sum_coord = 0;
  for (auto z : coord) sum_coord += z;
  EXPECT_EQ(sum_coord, 2 * pp);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), -1), pairs.end());  // the floor
  std::ifstream x(tmp / "run.xdmf");
  const std::string xdmf((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
  EXPECT_NE(xdmf.find("run.h5:/snapshots/000005/x"), std::string::npos);
  EXPECT_NE(xdmf.find("CollectionType=\"Temporal\""), std::string::npos);
}

TEST(SimCli, SameScenarioGivesIdenticalSnapshotsOnAnyThreadCount) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const std::string s = (tmp / "s.toml").string() + " -q --set run.duration=0.04";
  ASSERT_EQ(
      gd::test::run_command(run_cmd("--threads 1 run " + s + " -o " + (tmp / "a.h5").string()))
          .exit_code,
      0);
  ASSERT_EQ(
      gd::test::run_command(run_cmd("--threads 1 run " + s + " -o " + (tmp / "b.h5").string()))
          .exit_code,
      0);
  ASSERT_EQ(
      gd::test::run_command(run_cmd("--threads 2 run " + s + " -o " + (tmp / "c.h5").string()))
          .exit_code,
      0);
  expect_same_snapshots(tmp / "a.h5", tmp / "b.h5");
  expect_same_snapshots(tmp / "a.h5", tmp / "c.h5");
}

TEST(SimCli, ResumeAfterSigkillIsBitIdentical) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  ASSERT_EQ(
      gd::test::run_command(run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + full.string()))
          .exit_code,
      0);

  // After the second periodic checkpoint (t = 0.02 s) and well before the end (0.12 s).
  ASSERT_TRUE(killed_mid_run(tmp / "s.toml", part, 3, tmp / "log"))
      << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(part));

  // Resuming does not film (the live render's frames died with the process): the refusal says
  // how to film the run once it is complete, and touches nothing.
  const auto film = gd::test::run_command(
      run_cmd("run -q --resume " + part.string() + " --render " + (tmp / "c.avi").string()));
  EXPECT_EQ(film.exit_code, 2);
  EXPECT_NE(film.err.find("sim render " + part.string()), std::string::npos) << film.err;
  EXPECT_TRUE(fs::exists(tmp / "part.h5.parts"));

  const auto r = gd::test::run_command(run_cmd("run -q --resume " + part.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "part.h5.parts"));
  expect_same_snapshots(full, part);
  const H5Reader h(part);
  EXPECT_NE(h.string_attribute("/", "resumed_by").find("--resume"), std::string::npos);
  // Nothing left to resume now.
  EXPECT_EQ(gd::test::run_command(run_cmd("run -q --resume " + part.string())).exit_code, 1);
}

TEST(SimCli, SigintWritesACheckpointAndResumes) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  const std::string s = (tmp / "s.toml").string() + " --set run.duration=0.06";
  ASSERT_EQ(gd::test::run_command(run_cmd("run " + s + " -q -o " + full.string())).exit_code, 0);
  const pid_t pid = spawn({sim_tool(), "run", (tmp / "s.toml").string(), "--set",
                           "run.duration=0.06", "-q", "-o", part.string()},
                          tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(tmp / "part.h5.parts" / "segment-000002.h5"));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 128 + SIGINT);
  std::ifstream log(tmp / "log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("sim run --resume"), std::string::npos) << text;
  EXPECT_FALSE(gd::test::list_files(tmp / "part.h5.parts").empty());
  bool has_checkpoint = false;
  for (const auto& f : gd::test::list_files(tmp / "part.h5.parts"))
    has_checkpoint |= f.rfind("checkpoint-", 0) == 0;
  EXPECT_TRUE(has_checkpoint);
  // A fresh run must not overwrite the interrupted one.
  const auto clobber = gd::test::run_command(run_cmd("run " + s + " -q -o " + part.string()));
  EXPECT_EQ(clobber.exit_code, 1);
  EXPECT_NE(clobber.err.find("--resume"), std::string::npos);
  ASSERT_EQ(gd::test::run_command(run_cmd("run -q --resume " + part.string())).exit_code, 0);
  expect_same_snapshots(full, part);
}

// `sim peek` on a run stopped mid-way (as on a live one: the run is only read): a run file of the
// snapshots committed so far, each bit-identical to the same snapshot of the finished run; the
// run then resumes untouched. On a complete run or no run it says why.
TEST(SimCli, PeekGivesTheSnapshotsSoFarOfARunInProgress) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path part = tmp / "part.h5", so_far = tmp / "so_far.h5";
  ASSERT_TRUE(killed_mid_run(tmp / "s.toml", part, 4, tmp / "log"))
      << "the run finished before it could be stopped";
  const auto listing = gd::test::list_files(tmp / "part.h5.parts");
  const auto peek =
      gd::test::run_command(run_cmd("peek " + part.string() + " -o " + so_far.string()));
  ASSERT_EQ(peek.exit_code, 0) << peek.err;
  EXPECT_EQ(gd::test::list_files(tmp / "part.h5.parts"), listing) << "the run was changed";
  ASSERT_EQ(gd::test::run_command(run_cmd("run -q --resume " + part.string())).exit_code, 0);
  const RunReader a(so_far), b(part);
  ASSERT_GE(a.snapshots(), 3u);
  ASSERT_LT(a.snapshots(), b.snapshots());
  EXPECT_EQ(a.scenario(), b.scenario());
  EXPECT_EQ(a.radius(), b.radius());
  for (std::size_t k = 0; k < a.snapshots(); ++k) {
    EXPECT_EQ(a.time(k), b.time(k));
    for (const char* name : {"x", "v", "omega", "fn"})
      EXPECT_EQ(a.array(k, name), b.array(k, name)) << name << " of snapshot " << k;
  }
  // Complete now: nothing in progress to peek at.
  const auto done = gd::test::run_command(
      run_cmd("peek " + part.string() + " -o " + (tmp / "again.h5").string()));
  EXPECT_EQ(done.exit_code, 1);
  EXPECT_NE(done.err.find("the run is complete"), std::string::npos) << done.err;
  EXPECT_FALSE(fs::exists(tmp / "again.h5"));
  const auto none = gd::test::run_command(
      run_cmd("peek " + (tmp / "nothing.h5").string() + " -o " + (tmp / "n.h5").string()));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no run in progress"), std::string::npos) << none.err;
}

// The fault suite's cases (issue: analysis that never fools its user): a user's file in a folder
// named like the run's parts folder is neither deleted nor run over; a folder where the XDMF
// sidecar goes is named before the run, not after it; a folder is not a scenario; a --set key
// with an empty part is an error, not a silent no-op.
TEST(SimCli, AUsersFilesAndMistypedInputsAreRefusedBeforeAnyWork) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const std::string s = (tmp / "s.toml").string();
  fs::create_directories(tmp / "r.h5.parts");
  std::ofstream(tmp / "r.h5.parts" / "notes.txt") << "mine\n";
  auto r = gd::test::run_command(run_cmd("run " + s + " -q -o " + (tmp / "r.h5").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("notes.txt"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "r.h5.parts" / "notes.txt"));
  EXPECT_FALSE(fs::exists(tmp / "r.h5"));

  fs::create_directories(tmp / "x.xdmf");
  r = gd::test::run_command(run_cmd("run " + s + " -q -o " + (tmp / "x.h5").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("x.xdmf: is a folder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.h5"));
  EXPECT_FALSE(fs::exists(tmp / "x.h5.parts")) << "the run started anyway";

  fs::create_directories(tmp / "dir");
  for (const std::string& cmd :
       {"check " + (tmp / "dir").string() + " --no-estimate",
        "run " + (tmp / "dir").string() + " -q -o " + (tmp / "d.h5").string()}) {
    r = gd::test::run_command(run_cmd(cmd));
    EXPECT_EQ(r.exit_code, 1) << cmd;
    EXPECT_NE(r.err.find("is a folder, not a scenario file"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(tmp / "d.h5.parts"));

  for (const char* key : {".run.duration=1", "run..duration=1", "run.duration =1"}) {
    r = gd::test::run_command(run_cmd("check " + s + " --no-estimate --set '" + key + "'"));
    EXPECT_NE(r.exit_code, 0) << key;
    EXPECT_NE(r.err.find("--set"), std::string::npos) << r.err;
  }
  // After the user's file moves away, the same run goes through; the folder is gone with it.
  fs::remove(tmp / "r.h5.parts" / "notes.txt");
  r = gd::test::run_command(
      run_cmd("run " + s + " -q -o " + (tmp / "r.h5").string() + " --set run.duration=0.02"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "r.h5.parts"));
}

// A 10 mm poured bed with a 4 mm droplet: a packing prepared in a second.
void write_tiny_poured_bed(const fs::path& p) {
  std::ofstream(p)
      << "[run]\nduration = 0.002\n[box]\nwidth = 0.010\nheight = 0.03\nthickness = 0.004\n"
         "[packing]\nheight = 0.010\nmax_settle_time = 0.5\n"
         "[droplet]\nsize = 0.004\ndepth = 0.005\n[output]\nsnapshot_interval = 0.001\n";
}

TEST(SimCli, PrepareCachesThePackingForLaterRuns) {
  TempDir tmp;
  write_tiny_poured_bed(tmp / "p.toml");
  const std::string cache = " --cache-dir " + (tmp / "cache").string();
  const auto prep = gd::test::run_command(
      run_cmd("prepare " + (tmp / "p.toml").string() + " -o " + (tmp / "pk.h5").string() + cache));
  ASSERT_EQ(prep.exit_code, 0) << prep.err;
  EXPECT_EQ(gd::test::list_files(tmp / "cache").size(), 1u);
  const auto r1 = gd::test::run_command(
      run_cmd("run " + (tmp / "p.toml").string() + " -o " + (tmp / "a.h5").string() + cache));
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_NE(r1.err.find("packing from the cache"), std::string::npos) << r1.err;
  // A run from the written packing file starts from the same particles.
  const auto r2 = gd::test::run_command(
      run_cmd("run " + (tmp / "p.toml").string() + " -q -o " + (tmp / "b.h5").string() +
              " --set packing.method=file --set packing.file=pk.h5 --set droplet.enabled=false"));
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  expect_same_snapshots(tmp / "a.h5", tmp / "b.h5");
}

// A damaged packing cache entry (positions moved 0.1 mm with the file's structure intact, or
// bytes flipped in it) is not used: it is prepared afresh, with a warning, and the run starts
// from the same particles as a run from the intact entry.
TEST(SimCli, ADamagedPackingCacheIsPreparedAfresh) {
  TempDir tmp;
  write_tiny_poured_bed(tmp / "p.toml");
  const std::string cache = " --cache-dir " + (tmp / "cache").string();
  const auto run = [&](const std::string& out) {
    return gd::test::run_command(
        run_cmd("run " + (tmp / "p.toml").string() + " -o " + (tmp / out).string() + cache));
  };
  ASSERT_EQ(run("a.h5").exit_code, 0);
  const auto files = gd::test::list_files(tmp / "cache");
  ASSERT_EQ(files.size(), 1u);
  const fs::path entry = tmp / "cache" / files[0];
  // 1. Positions moved by 0.1 mm, written through HDF5: a valid file with other contents.
  {
    const hid_t f = H5Fopen(entry.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t d = H5Dopen2(f, "packing/x", H5P_DEFAULT);
    ASSERT_GE(d, 0);
    const hid_t space = H5Dget_space(d);
    std::vector<double> x(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
    for (std::size_t i = 0; i < x.size(); i += 3) x[i] += 1e-4;
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
  }
  auto r = run("b.h5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("do not match their checksum"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("preparing it afresh"), std::string::npos) << r.err;
  expect_same_snapshots(tmp / "a.h5", tmp / "b.h5");
  // 2. Bytes flipped in the middle of the file: whatever they hit, the entry is not used.
  {
    std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
    const auto size = static_cast<long>(fs::file_size(entry));
    for (long at = size / 3; at < size / 3 + 64; ++at) {
      f.seekg(at);
      const int c = f.get();
      f.seekp(at);
      f.put(static_cast<char>(c ^ 0x5a));
    }
  }
  r = run("c.h5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("preparing it afresh"), std::string::npos) << r.err;
  expect_same_snapshots(tmp / "a.h5", tmp / "c.h5");
  // The entry is whole again: the next run reads it.
  r = run("d.h5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("packing from the cache"), std::string::npos) << r.err;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Issue 9, defect 6: one process per run. A second `sim run` or `--resume` on a live run fails
// at once naming the folder and the holder's pid, and the live run completes unharmed.
TEST(SimCli, ASecondProcessOnALiveRunFailsAtOnceAndTouchesNothing) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  ASSERT_EQ(
      gd::test::run_command(run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + full.string()))
          .exit_code,
      0);
  const pid_t pid =
      spawn({sim_tool(), "run", (tmp / "s.toml").string(), "-q", "-o", part.string()}, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(tmp / "part.h5.parts" / "checkpoint-000001.h5"));
  const std::string dir = (tmp / "part.h5.parts").string();
  for (const std::string& args : {"run " + (tmp / "s.toml").string() + " -q -o " + part.string(),
                                  "run -q --resume " + part.string()}) {
    const auto r = gd::test::run_command(run_cmd(args));
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_NE(r.err.find("sim: error: " + dir + ": a run is in progress here (pid " +
                         std::to_string(pid) + ")"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_text(tmp / "log");
  EXPECT_FALSE(fs::exists(tmp / "part.h5.parts"));
  expect_same_snapshots(full, part);
}

// A segment damaged on disk (a truncated file) is reported, set aside and re-simulated from the
// last good checkpoint; the run still comes out bit-identical.
TEST(SimCli, ResumeRedoesADamagedSegmentFromTheCheckpointBefore) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  ASSERT_EQ(
      gd::test::run_command(run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + full.string()))
          .exit_code,
      0);
  const pid_t pid =
      spawn({sim_tool(), "run", (tmp / "s.toml").string(), "-q", "-o", part.string()}, tmp / "log");
  ASSERT_GT(pid, 0);
  const fs::path dir = tmp / "part.h5.parts";
  ASSERT_TRUE(gd::test::wait_for_file(dir / "checkpoint-000004.h5"));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  ASSERT_TRUE(fs::exists(dir / "checkpoint-000003.h5"));  // the generation before is kept
  fs::resize_file(dir / "segment-000004.h5", fs::file_size(dir / "segment-000004.h5") / 2);
  const auto r = gd::test::run_command(run_cmd("run -q --resume " + part.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("sim: warning: " + (dir / "segment-000004.h5").string()), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("re-simulated from step"), std::string::npos) << r.err;
  expect_same_snapshots(full, part);
}

// A run that fails after its first checkpoint keeps the checkpoints (it can be resumed once the
// cause is fixed) and says so; nothing that could be resumed is deleted.
TEST(SimCli, AFailedRunKeepsItsCheckpointsAndResumes) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  const std::string s = (tmp / "s.toml").string() + " --set run.duration=0.05";
  ASSERT_EQ(gd::test::run_command(run_cmd("run " + s + " -q -o " + full.string())).exit_code, 0);
  const pid_t pid = spawn({sim_tool(), "run", (tmp / "s.toml").string(), "--set",
                           "run.duration=0.05", "-q", "-o", part.string()},
                          tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(tmp / "part.h5.parts" / "checkpoint-000001.h5"));
  // A folder where the run file should go: the assembly at the end cannot write it.
  fs::create_directory(part);
  std::ofstream(part / "keep.txt") << "mine";
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string log = read_text(tmp / "log");
  EXPECT_NE(log.find("the checkpoints are kept"), std::string::npos) << log;
  EXPECT_NE(log.find("sim run --resume " + part.string()), std::string::npos) << log;
  EXPECT_EQ(read_text(part / "keep.txt"), "mine");
  ASSERT_TRUE(fs::is_directory(tmp / "part.h5.parts"));
  fs::remove_all(part);
  const auto r = gd::test::run_command(run_cmd("run -q --resume " + part.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_snapshots(full, part);
}

// Issue 9, weak messages: unusable outputs and resumptions are named before the first step.
// Issue 25 item 7 (LAMMPS users continue from a restart with a new run length): `--resume
// RUN.h5 --until T` continues a complete run from its /restart state, or an interrupted one past
// its duration, and gives the snapshots of one run to T bit for bit (on another thread count).
TEST(SimCli, UntilContinuesACompleteOrAnInterruptedRunAsOneLongRun) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");  // 0.12 s
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5", cut = tmp / "cut.h5";
  const std::string scenario = (tmp / "s.toml").string();
  ASSERT_EQ(gd::test::run_command(run_cmd("run " + scenario + " -q -o " + full.string())).exit_code,
            0);
  // A complete run of 0.06 s, continued to 0.12 s.
  ASSERT_EQ(gd::test::run_command(run_cmd("--threads 1 run " + scenario + " -q -o " +
                                          part.string() + " --set run.duration=0.06"))
                .exit_code,
            0);
  const auto r = gd::test::run_command(
      run_cmd("--threads 2 run -q --resume " + part.string() + " --until 0.12"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "part.h5.parts"));
  expect_same_snapshots(full, part);
  {
    const H5Reader a(full), b(part);
    EXPECT_EQ(a.read<double>("restart/state/x"), b.read<double>("restart/state/x"));
    EXPECT_EQ(a.read<double>("restart/history/xi"), b.read<double>("restart/history/xi"));
    EXPECT_EQ(b.number_attribute("/", "time"), a.number_attribute("/", "time"));
    const std::string ov = b.string_attribute("/", "scenario_overrides");
    EXPECT_NE(ov.find("run.duration=0.06\nrun.duration=0.12\n"), std::string::npos) << ov;
    EXPECT_NE(b.string_attribute("/", "resumed_by").find("--until 0.12"), std::string::npos);
  }
  // A time it has reached already: refused, the run file untouched, no parts left.
  const std::string before = read_text(part);
  const auto early =
      gd::test::run_command(run_cmd("run -q --resume " + part.string() + " --until 0.1"));
  EXPECT_EQ(early.exit_code, 1);
  EXPECT_NE(early.err.find("already at t = 0.12"), std::string::npos) << early.err;
  EXPECT_EQ(std::count(early.err.begin(), early.err.end(), '\n'), 1) << early.err;
  EXPECT_EQ(read_text(part), before);
  EXPECT_FALSE(fs::exists(tmp / "part.h5.parts"));
  // Without --resume it means nothing; without --until a complete run says how to continue it.
  EXPECT_EQ(gd::test::run_command(
                run_cmd("run " + scenario + " -q -o " + (tmp / "x.h5").string() + " --until 1"))
                .exit_code,
            2);
  const auto done = gd::test::run_command(run_cmd("run -q --resume " + part.string()));
  EXPECT_EQ(done.exit_code, 1);
  EXPECT_NE(done.err.find("--until"), std::string::npos) << done.err;

  // An extension killed after its own checkpoints: the run file is still the complete 0.12 s
  // run, and a plain --resume finishes the extension (to 0.24 s, the time it was given).
  const pid_t pid =
      spawn({sim_tool(), "run", "-q", "--resume", part.string(), "--until", "0.24"}, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(tmp / "part.h5.parts" / "segment-000004.h5"));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the extension finished before it could be killed";
  EXPECT_EQ(read_text(part), before);
  const auto rest = gd::test::run_command(run_cmd("run -q --resume " + part.string()));
  ASSERT_EQ(rest.exit_code, 0) << rest.err;
  {
    const RunReader a(full), b(part);
    ASSERT_EQ(b.snapshots(), 25u);
    EXPECT_DOUBLE_EQ(b.time(24), 0.24);
    for (std::size_t k = 0; k < a.snapshots(); ++k)
      EXPECT_EQ(a.array(k, "x"), b.array(k, "x")) << "snapshot " << k;
  }

  // An interrupted run continued past the duration it was started with.
  ASSERT_TRUE(killed_mid_run(tmp / "s.toml", cut, 3, tmp / "log2"))
      << "the run finished before it could be killed";
  const auto c =
      gd::test::run_command(run_cmd("run -q --resume " + cut.string() + " --until 0.14"));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  {
    const RunReader a(full), b(cut);
    ASSERT_EQ(b.snapshots(), 15u);
    for (std::size_t k = 0; k < a.snapshots(); ++k)
      EXPECT_EQ(a.array(k, "x"), b.array(k, "x")) << "snapshot " << k;
  }
}

TEST(SimCli, UnusableOutputsAndResumptionsAreNamedUpFront) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  fs::create_directory(tmp / "d.h5");
  const auto d = gd::test::run_command(
      run_cmd("run " + (tmp / "s.toml").string() + " -q -o " + (tmp / "d.h5").string()));
  EXPECT_EQ(d.exit_code, 1);
  EXPECT_NE(d.err.find((tmp / "d.h5").string() + ": is a folder"), std::string::npos) << d.err;
  EXPECT_FALSE(fs::exists(tmp / "d.h5.parts"));
  std::ofstream(tmp / "text.h5") << "not hdf5\n";
  const auto t = gd::test::run_command(run_cmd("run -q --resume " + (tmp / "text.h5").string()));
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.err.find("not a run file"), std::string::npos) << t.err;
  EXPECT_EQ(t.err.find("complete"), std::string::npos) << t.err;
  EXPECT_EQ(read_text(tmp / "text.h5"), "not hdf5\n");
  const auto n = gd::test::run_command(run_cmd("run -q --resume " + (tmp / "none.h5").string()));
  EXPECT_EQ(n.exit_code, 1);
  EXPECT_NE(n.err.find("no interrupted run"), std::string::npos) << n.err;
}

}  // namespace
}  // namespace gd::sim
