// The gas in runs as a user makes them: [gas] keys and their errors, gas fields in snapshots
// and the XDMF sidecar, bit-identical --resume with the gas on, the fluidized preset, `sim umf`.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "sim/io/snapshot.hpp"
#include "sim/io/umf_sweep.hpp"
#include "sim/scene/scenario.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

namespace gd::sim {
namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

const std::string kGas = "[gas]\nmodel = \"vans\"\nU = 0.8\n";

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "s.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(GasScenario, KeysAndTheirErrors) {
  const Scenario sc = parse_scenario(kGas + "cell_size = 0.01\ndrag = \"schiller_naumann\"\n", "s");
  EXPECT_EQ(sc.gas.model, "vans");
  EXPECT_DOUBLE_EQ(sc.gas.U, 0.8);
  EXPECT_DOUBLE_EQ(sc.gas.cell_size, 0.01);
  EXPECT_EQ(sc.gas.drag, "schiller_naumann");
  EXPECT_DOUBLE_EQ(sc.gas.eps_clamp, 0.4);
  const Scenario r = parse_scenario("[gas]\nmodel = \"vans\"\nU_over_Umf = 0.95\nUmf = 1.2\n", "s");
  EXPECT_DOUBLE_EQ(r.gas.U, 0.95 * 1.2);
  const std::pair<std::string, std::string> bad[] = {
      {"[gas]\nmodel = \"vans\"\n", "s.toml: gas.U:"},
      {"[gas]\nmodel = \"vans\"\nU = 0\n", "s.toml: gas.U: must be > 0"},
      {"[gas]\nmodel = \"vans\"\nU = -1\n", "s.toml: gas.U: must be > 0"},
      {"[gas]\nmodel = \"vans\"\nU_over_Umf = 0.9\n", "s.toml: gas.Umf: required"},
      {"[gas]\nmodel = \"vans\"\nU = 1\nU_over_Umf = 0.9\nUmf = 1\n", "s.toml: gas.U_over_Umf:"},
      {kGas + "cell_size = 0.003\n", "s.toml: gas.cell_size: 0.003 m is smaller than 2 particle"},
      {kGas + "cell_size = 0.007\n", "s.toml: gas.cell_size: the grid does not cover the box"},
      {kGas + "dt = 1.5e-5\n", "s.toml: gas.dt: 1.5e-05 s is not a whole number of DEM steps"},
      {kGas + "coupling_interval = 15\n", "s.toml: gas.coupling_interval: must be a whole"},
      {kGas + "drag = \"ergun\"\n", "s.toml: gas.drag: unknown drag law"},
      {kGas + "void_fraction = \"pcm\"\n", "s.toml: gas.void_fraction: unknown model"},
      {kGas + "alpha_min = 1.5\n", "s.toml: gas.alpha_min:"},
      {kGas + "eps_clamp = -0.1\n", "s.toml: gas.eps_clamp:"},
      {kGas + "density = 0\n", "s.toml: gas.density:"},
      {kGas + "viscosity = -1\n", "s.toml: gas.viscosity:"},
      {kGas + "tolerance = 2\n", "s.toml: gas.tolerance:"},
      {kGas + "preconditioner = \"amg\"\n", "s.toml: gas.preconditioner: unknown"},
      {kGas + "bogus = 1\n", "s.toml: gas.bogus: unknown key"},
  };
  for (const auto& [text, want] : bad)
    EXPECT_NE(error_of(text).find(want), std::string::npos) << error_of(text);
}

std::string sim_tool() {
  return gd::test::tool("sim").string();
}

// ~600 bulk particles from a lattice falling into a 20 mm wide, 10 mm thick box through an
// upflow, with vibration: 0.06 s, checkpoints every 0.01 s.
void write_scenario(const fs::path& p) {
  std::ofstream f(p);
  f << "[run]\nduration = 0.06\n"
       "[box]\nwidth = 0.020\nheight = 0.05\nthickness = 0.010\n"
       "[vibration]\namplitude = 0.001\nfrequency = 20\n"
       "[packing]\nmethod = \"lattice\"\nheight = 0.025\n"
       "[output]\nsnapshot_interval = 0.01\ncheckpoint_interval = 0.01\n"
    << kGas;
}

void expect_same_snapshots(const fs::path& a, const fs::path& b) {
  const RunReader ra(a), rb(b);
  ASSERT_EQ(ra.snapshots(), rb.snapshots());
  ASSERT_GT(ra.snapshots(), 1u);
  for (std::size_t k = 0; k < ra.snapshots(); ++k) {
    for (const char* name : {"x", "v", "gas/eps", "gas/p", "gas/superficial_velocity", "gas/drag"})
      EXPECT_EQ(ra.array(k, name), rb.array(k, name)) << name << " of snapshot " << k;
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

TEST(GasRun, SnapshotsCarryTheGasAndResumeIsBitIdentical) {
  TempDir tmp;
  write_scenario(tmp / "s.toml");
  const fs::path full = tmp / "full.h5", part = tmp / "part.h5";
  const auto f = gd::test::run_command(sim_tool() + " run " + (tmp / "s.toml").string() + " -o " +
                                       full.string());
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_NE(f.err.find("gas: cg "), std::string::npos) << "thermo line";
  {
    const RunReader r(full);
    const auto eps = r.array(3, "gas/eps");
    ASSERT_EQ(eps.size(), 4u * 10 * 2);
    EXPECT_LT(*std::min_element(eps.begin(), eps.end()), 0.7);
    EXPECT_DOUBLE_EQ(*std::max_element(eps.begin(), eps.end()), 1.0);
    const auto drag = r.array(3, "gas/drag");
    double up = 0;
    for (std::size_t i = 1; i < drag.size(); i += 3) up += drag[i];
    EXPECT_GT(up, 0);
    std::ifstream x(tmp / "full.xdmf");
    const std::string text((std::istreambuf_iterator<char>(x)), {});
    EXPECT_NE(text.find("3DCoRectMesh"), std::string::npos);
    EXPECT_NE(text.find("/gas/superficial_velocity"), std::string::npos);
  }
  const pid_t pid =
      spawn({sim_tool(), "run", (tmp / "s.toml").string(), "-q", "-o", part.string()}, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(tmp / "part.h5.parts" / "segment-000003.h5"));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  const auto r = gd::test::run_command(sim_tool() + " run -q --resume " + part.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_snapshots(full, part);
}

TEST(GasRun, FluidizedPresetRuns) {
  // The preset's pour takes minutes here; the test starts from a lattice instead.
  TempDir tmp;
  const fs::path preset = gd::test::source_dir() / "sim/scene/presets/fluidized_small_bed.toml";
  const auto r = gd::test::run_command(sim_tool() + " run " + preset.string() +
                                       " -q --no-cache -o " + (tmp / "run.h5").string() +
                                       " --set run.duration=0.01 --set packing.method=\"lattice\""
                                       " --set droplet.enabled=false");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RunReader rr(tmp / "run.h5");
  EXPECT_EQ(rr.snapshots(), 2u);
}

TEST(GasUmf, FindsTheCrossingOfThePackedBranchAndThePlateau) {
  for (const double umf : {0.8, 1.1, 1.3}) {
    UmfResult r;
    r.weight = 7000;
    for (int k = 0; k < 16; ++k) {
      const double U = 1.8 - 0.1 * k;
      const double packed = r.weight * (0.7 * U / umf + 0.3 * U * U / (umf * umf));
      r.points.push_back({U, std::min(packed, 0.97 * r.weight), 0.41, 0.3});
    }
    find_umf(r);
    EXPECT_NEAR(r.plateau, 0.97 * r.weight, 1e-9);
    // The crossing with the plateau (3 % below the weight), not the weight itself.
    const double a = 0.7 / umf, b = 0.3 / (umf * umf);
    const double want = (-a + std::sqrt(a * a + 4 * b * 0.97)) / (2 * b);
    EXPECT_NEAR(r.umf, want, 1e-6) << umf;
  }
}

}  // namespace
}  // namespace gd::sim
