// `mpirun -np N sim run` (docs/parallel.md): one run decomposed over N ranks gives the same bits
// as the plain binary, whatever N (oversubscribed on the 2-core test machine), particles that
// change rank keep their contact histories, and checkpoints resume on another rank count.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <hdf5.h>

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

using gd::test::mpirun_args;

std::string mpirun(int np, const std::string& args) {
  std::string c;
  for (const auto& a : mpirun_args(np)) c += a + " ";
  return c + sim_tool() + " " + args;
}

// A poured bed of ~900 particles with a droplet, shaken hard (Γ ≈ 5) so that particles move
// across the slabs; 2,000 steps. The packing is prepared once and cached in the test's folder.
// With `gas`, fluidized by the VANS gas on a 5 x 8 x 1 grid of 6 mm cells, replicated on every
// rank.
void write_bed(const fs::path& p, double duration = 0.02, bool gas = false) {
  std::ofstream f(p);
  f << "[run]\nduration = " << duration
    << "\n"
       "[box]\nwidth = 0.030\nheight = 0.048\nthickness = 0.006\n"
       "[vibration]\namplitude = 0.002\nfrequency = 25\n"
       "[packing]\nmethod = \"pour\"\nheight = 0.020\ncache_dir = \"cache\"\n"
       "[droplet]\nsize = 0.008\ndepth = 0.010\n"
       "[output]\nsnapshot_interval = 0.0025\ncheckpoint_interval = 0.0025\n"
       "double_precision = true\ncontacts = true\n";
  if (gas) f << "[gas]\nmodel = \"vans\"\nU = 1.2\ncell_size = 0.006\ndt = 1e-4\n";
}

// Every snapshot array of two run files, compared bit for bit.
void expect_same_snapshots(const fs::path& a, const fs::path& b) {
  const RunReader ra(a), rb(b);
  ASSERT_EQ(ra.snapshots(), rb.snapshots());
  ASSERT_GT(ra.snapshots(), 1u);
  for (std::size_t k = 0; k < ra.snapshots(); ++k) {
    EXPECT_EQ(ra.time(k), rb.time(k));
    for (const char* name : {"x", "v", "omega", "fn", "contacts/fn"})
      EXPECT_EQ(ra.array(k, name), rb.array(k, name)) << name << " of snapshot " << k;
    EXPECT_EQ(ra.coordination(k), rb.coordination(k)) << "snapshot " << k;
    const auto pairs = [&](const RunReader& r) {
      return r.h5().read<std::int32_t>(snapshot_group(static_cast<long>(k)) + "/contacts/pairs");
    };
    EXPECT_EQ(pairs(ra), pairs(rb)) << "contact pairs of snapshot " << k;
    if (!ra.has(snapshot_group(static_cast<long>(k)) + "/gas")) continue;
    for (const char* name : {"gas/eps", "gas/p", "gas/superficial_velocity", "gas/drag"})
      EXPECT_EQ(ra.array(k, name), rb.array(k, name)) << name << " of snapshot " << k;
  }
}

// "..., 4 ranks (2 x 2 blocks, 310 ghosts, 123 migrations)" of the run's last line.
std::smatch run_line(const std::string& err) {
  std::smatch m;
  std::regex_search(
      err, m,
      std::regex(R"((\d+) ranks \((\d+) x (\d+) blocks, (\d+) ghosts, (\d+) migrations\))"));
  return m;
}
long migrations(const std::string& err) {
  const std::smatch m = run_line(err);
  return m.empty() ? -1 : std::stol(m[5]);
}
std::string blocks(const std::string& err) {
  const std::smatch m = run_line(err);
  return m.empty() ? "" : m[2].str() + " x " + m[3].str();
}

TEST(Decomposition, BedWithDropletIsBitIdenticalOn1_2And4Ranks) {
  TempDir tmp;
  write_bed(tmp / "s.toml");
  const std::string s = (tmp / "s.toml").string() + " --no-cache";
  const auto plain =
      gd::test::run_command(sim_tool() + " run " + s + " -q -o " + (tmp / "plain.h5").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  for (int np : {1, 2, 4}) {
    const fs::path out = tmp / ("np" + std::to_string(np) + ".h5");
    // Two threads per rank on the 2-rank run: ranks and threads combine.
    const auto r = gd::test::run_command(
        mpirun(np, "run " + s + " -o " + out.string() + (np == 2 ? " --threads 2" : "")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    SCOPED_TRACE(std::to_string(np) + " ranks");
    expect_same_snapshots(tmp / "plain.h5", out);
    // Particles did cross between blocks (with their histories); 4 ranks cut this bed (30 mm
    // wide, 20 mm deep) into 2 x 2 blocks, whose corners send ghosts to the diagonal block.
    if (np > 1) {
      EXPECT_GT(migrations(r.err), 0) << r.err;
      EXPECT_EQ(blocks(r.err), np == 4 ? "2 x 2" : "2 x 1") << r.err;
    }
  }
}

// The same with the gas: the particle→cell sums are made over each rank's own particles in
// fixed point and summed over the ranks, so every rank solves the same gas.
TEST(Decomposition, FluidizedBedIsBitIdenticalOn2And4Ranks) {
  TempDir tmp;
  write_bed(tmp / "s.toml", 0.01, true);
  const std::string s = (tmp / "s.toml").string();
  const auto plain =
      gd::test::run_command(sim_tool() + " run " + s + " -q -o " + (tmp / "plain.h5").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  for (int np : {2, 4}) {
    const fs::path out = tmp / ("np" + std::to_string(np) + ".h5");
    const auto r = gd::test::run_command(mpirun(np, "run " + s + " -q -o " + out.string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    SCOPED_TRACE(std::to_string(np) + " ranks");
    expect_same_snapshots(tmp / "plain.h5", out);
  }
  const RunReader run(tmp / "plain.h5");
  ASSERT_TRUE(run.has(snapshot_group(1) + "/gas/drag"));
}

// A block of three spheres launched along the floor (kinetic friction with the floor, and
// collisions inside the block as the faster back sphere catches up) slides across the 2-rank
// cut: with 15 spectators at rest spread evenly along the back wall, the cut (the median x)
// starts near x = 11 mm, ahead of the block (x < 9.5 mm), and ends near 17 mm, behind it
// (x > 19 mm). The wall and pair histories must move with the particles, or the friction, and
// so the trajectory, would differ from the one-rank run.
// The gas grid's columns divided over the ranks (sim/gas/gas_columns.hpp): the solver alone,
// on grids whose pressure solve has one level (≤ 64 cells) or several, odd and even column
// counts, and more ranks than column pairs (a rank without columns), stepped 6 times through a
// random moving bed: every face velocity, viscous term, pressure, CG iteration count and
// continuity residual the same bits on 2, 3 and 4 ranks as in one process.
TEST(Decomposition, GasSolverIsBitIdenticalOnAnyRankCount) {
  TempDir dir;
  const std::string worker = gd::test::tool("test_gas_mpi_worker").string();
  const auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (const char* dims : {"80 120 2", "13 20 3", "6 40 2", "4 9 1", "33 17 1"}) {
    const fs::path one = dir.path() / "one.bin";
    ASSERT_EQ(std::system((worker + " " + dims + " 6 " + one.string()).c_str()), 0) << dims;
    const std::string want = read(one);
    ASSERT_GT(want.size(), 1000u);
    for (const int np : {2, 3, 4}) {
      const fs::path many = dir.path() / ("np" + std::to_string(np) + ".bin");
      std::string c;
      for (const auto& a : mpirun_args(np)) c += a + " ";
      ASSERT_EQ(std::system((c + worker + " " + dims + " 6 " + many.string()).c_str()), 0)
          << dims << " on " << np << " ranks";
      EXPECT_TRUE(read(many) == want) << dims << " on " << np << " ranks";
    }
  }
}

TEST(Decomposition, SlidingBlockAcrossTheCutKeepsItsFriction) {
  TempDir tmp;
  {
    std::ofstream f(tmp / "s.toml");
    f << "[run]\nduration = 0.04\n"
         "[box]\nwidth = 0.030\nheight = 0.02\nthickness = 0.006\n"
         "[vibration]\namplitude = 0\nfrequency = 0\n"
         "[packing]\nmethod = \"particles\"\n"
         "[output]\nsnapshot_interval = 0.005\ndouble_precision = true\ncontacts = true\n";
    const double r = 0.5 * 0.0017;
    for (int k = 0; k < 15; ++k)
      f << "[[particles]]\nposition = [" << 0.001 + 0.002 * k << ", " << r << ", 0.0045]\n";
    const double v[3] = {0.5, 0.42, 0.4};
    for (int k = 0; k < 3; ++k)
      f << "[[particles]]\nposition = [" << 0.006 + 0.00172 * k << ", " << r
        << ", 0.0015]\nvelocity = [" << v[k] << ", 0, 0]\n";
  }
  const std::string s = (tmp / "s.toml").string() + " --no-cache";
  const auto one =
      gd::test::run_command(sim_tool() + " run " + s + " -q -o " + (tmp / "one.h5").string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two =
      gd::test::run_command(mpirun(2, "run " + s + " -o " + (tmp / "two.h5").string()));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  expect_same_snapshots(tmp / "one.h5", tmp / "two.h5");
  EXPECT_GT(migrations(two.err), 0) << two.err;

  const RunReader run(tmp / "one.h5");
  const std::size_t last = run.snapshots() - 1;
  const auto x0 = run.array(0, "x"), x1 = run.array(last, "x");
  const auto v1 = run.array(last, "v"), w1 = run.array(last, "omega");
  const double t = run.time(last);
  double p0 = 0, p1 = 0;
  const auto v0 = run.array(0, "v");
  for (std::size_t i = 15; i < 18; ++i) {
    SCOPED_TRACE("block sphere " + std::to_string(i));
    EXPECT_LT(x0[3 * i], 0.0095);
    EXPECT_GT(x1[3 * i], 0.019);
    // The floor's friction spun it up about z (forward: ω_z < 0; rolling would be v/r ≈ 400).
    EXPECT_LT(w1[3 * i + 2], -50.0);
    p0 += v0[3 * i];
    p1 += v1[3 * i];
  }
  // and slowed the block (the spectators never touch it).
  EXPECT_LT(p1, 0.9 * p0) << "after " << t << " s";
}

// The processes whose parent is `pid` (mpirun's ranks).
std::vector<pid_t> children(pid_t pid) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    // pid (comm) state ppid ...: comm may hold spaces, so parse from the last ')'.
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 1));
    std::string state;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == pid) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && line.size() > close + 2 && line[close + 2] != 'Z';
}

// Starts the command (mpirun, or the plain binary) in a process group of its own.
pid_t spawn_group(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawnattr_t at;
  posix_spawnattr_init(&at);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&at, 0);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0], &fa, &at, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  return rc == 0 ? pid : -1;
}

// Kills a run (all its processes) once its third segment is committed, then resumes it with
// `resume` ranks (0: the plain binary).
void kill_and_resume(const TempDir& tmp, const std::vector<std::string>& start, int resume,
                     const fs::path& part) {
  const pid_t pid = spawn_group(start, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(fs::path(part.string() + ".parts") / "segment-000003.h5"));
  // A crash of the whole job: the ranks and mpirun at once.
  const std::vector<pid_t> ranks = children(pid);
  for (pid_t c : ranks) kill(c, SIGKILL);
  kill(-pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  // Until every rank is dead (a zombie holds no lock).
  for (pid_t c : ranks)
    for (int i = 0; i < 500 && alive(c); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  ASSERT_FALSE(fs::exists(part));
  const std::string args = "run -q --resume " + part.string();
  const auto r = gd::test::run_command(resume > 0 ? mpirun(resume, args) : sim_tool() + " " + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(Decomposition, CheckpointsResumeOnAnotherRankCount) {
  TempDir tmp;
  // With the gas: a resumed rank reads the gas state too.
  write_bed(tmp / "s.toml", 0.015, true);
  const std::string s = (tmp / "s.toml").string();
  const fs::path full = tmp / "full.h5";
  const auto r =
      gd::test::run_command(sim_tool() + " run " + s + " --no-cache -q -o " + full.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    // Written by 2 ranks, resumed by the plain binary.
    SCOPED_TRACE("2 ranks -> 1");
    std::vector<std::string> start = mpirun_args(2);
    const fs::path part = tmp / "a.h5";
    for (const std::string& a :
         {sim_tool(), std::string("run"), s, std::string("-q"), std::string("-o"), part.string()})
      start.push_back(a);
    kill_and_resume(tmp, start, 0, part);
    expect_same_snapshots(full, part);
  }
  {
    SCOPED_TRACE("1 rank -> 3");
    const fs::path part = tmp / "b.h5";
    kill_and_resume(tmp, {sim_tool(), "run", s, "-q", "-o", part.string()}, 3, part);
    expect_same_snapshots(full, part);
  }
}

// SIGUSR1 to mpirun (which forwards it to every rank as it is; a batch system's warning signal)
// stops all ranks at the same step with one checkpoint, from which the run resumes exactly.
TEST(Decomposition, Sigusr1ToMpirunCheckpointsAndResumes) {
  TempDir tmp;
  write_bed(tmp / "s.toml", 0.03);  // long enough to be still running when signalled
  const std::string s = (tmp / "s.toml").string();
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  ASSERT_EQ(gd::test::run_command(sim_tool() + " run " + s + " -q -o " + full.string()).exit_code,
            0);
  std::vector<std::string> start = mpirun_args(2);
  for (const std::string& a : {sim_tool(), std::string("run"), s, std::string("-o"), part.string()})
    start.push_back(a);
  const pid_t pid = spawn_group(start, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(fs::path(part.string() + ".parts") / "segment-000002.h5"));
  kill(pid, SIGUSR1);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  std::ifstream log(tmp / "log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  ASSERT_EQ(WEXITSTATUS(status), 128 + SIGUSR1) << text;
  // One line from rank 0 only.
  const std::string stop = "checkpoint written. Continue with: sim run --resume";
  ASSERT_NE(text.find(stop), std::string::npos) << text;
  EXPECT_EQ(text.find(stop), text.rfind(stop)) << text;
  const auto r = gd::test::run_command(sim_tool() + " run -q --resume " + part.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_snapshots(full, part);
}

// A checkpoint of the earlier format (internal order, the Verlet list stored, no state/x_ref)
// is refused with one line, and its checkpoints are kept.
TEST(Decomposition, RefusesAnOldFormatCheckpoint) {
  TempDir tmp;
  write_bed(tmp / "s.toml", 0.015);
  const fs::path part = tmp / "a.h5";
  const pid_t pid = spawn_group(
      {sim_tool(), "run", (tmp / "s.toml").string(), "-q", "-o", part.string()}, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(fs::path(part.string() + ".parts") / "segment-000002.h5"));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  int stripped = 0;
  for (const auto& f : fs::directory_iterator(part.string() + ".parts")) {
    // Whole checkpoints only (a kill may leave one half written, as *.partial).
    const std::string name = f.path().filename().string();
    if (name.rfind("checkpoint-", 0) != 0 || name.find(".partial") != std::string::npos ||
        name.find(".damaged") != std::string::npos)
      continue;
    const hid_t h = H5Fopen(f.path().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(h, 0);
    EXPECT_GE(H5Ldelete(h, "state/x_ref", H5P_DEFAULT), 0);
    H5Fclose(h);
    ++stripped;
  }
  ASSERT_GT(stripped, 0);
  const auto before = gd::test::list_files(part.string() + ".parts");
  const auto r = gd::test::run_command(sim_tool() + " run -q --resume " + part.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("a checkpoint of an older granudrop"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // The checkpoints stay (what came after the newest one is dropped, as on any resumption).
  const auto after = gd::test::list_files(part.string() + ".parts");
  for (const auto& f : before) {
    if (f.rfind("checkpoint-", 0) != 0 || f.find(".partial") != std::string::npos) continue;
    EXPECT_NE(std::find(after.begin(), after.end(), f), after.end()) << f;
  }
  EXPECT_FALSE(fs::exists(part));
}

TEST(Decomposition, RefusesWhatIsNotDecomposed) {
  TempDir tmp;
  write_bed(tmp / "s.toml");
  const auto r = gd::test::run_command(
      mpirun(2, "run " + (tmp / "s.toml").string() + " --no-cache -q -o " +
                    (tmp / "r.h5").string() + " --render " + (tmp / "c.avi").string()));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("sim render RUN.h5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "r.h5"));
  EXPECT_FALSE(fs::exists(tmp / "c.avi"));
  // Incomplete Cholesky is a serial factorization: the divided pressure solve needs multigrid.
  write_bed(tmp / "g.toml", 0.02, true);
  const auto g = gd::test::run_command(
      mpirun(2, "run " + (tmp / "g.toml").string() + " --no-cache -q -o " +
                    (tmp / "g.h5").string() + " --set gas.preconditioner=\\\"ic\\\""));
  EXPECT_NE(g.exit_code, 0);
  EXPECT_NE(g.err.find("gas.preconditioner"), std::string::npos) << g.err;
  EXPECT_NE(g.err.find("one rank only"), std::string::npos) << g.err;
  EXPECT_FALSE(fs::exists(tmp / "g.h5"));
}

}  // namespace
}  // namespace gd::sim
