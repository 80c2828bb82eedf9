// The CLI contract shared by every tool (checked on `frames` and `synthclip`): --help with an
// example, --version, usage errors exit 2, runtime errors exit 1 as `tool: error: where: reason`
// with no output left behind, and options from a --config file.
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::run_command;
using gd::test::TempDir;

std::string frames() {
  return gd::test::tool("frames").string();
}

TEST(Cli, HelpShowsAnExampleAndVersionNamesTheProject) {
  for (const char* t : {"frames", "synthclip", "piv", "validate"}) {
    const auto help = run_command(gd::test::tool(t).string() + " --help");
    EXPECT_EQ(help.exit_code, 0) << t;
    EXPECT_NE(help.out.find("Example"), std::string::npos) << t;
    EXPECT_NE(help.out.find("--quiet"), std::string::npos) << t;
    EXPECT_NE(help.out.find("--config"), std::string::npos) << t;
    const auto v = run_command(gd::test::tool(t).string() + " --version");
    EXPECT_EQ(v.exit_code, 0) << t;
    EXPECT_EQ(v.out.rfind(std::string(t) + " (granudrop) 0.", 0), 0u) << t << ": " << v.out;
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  auto r = run_command(frames());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("frames: error: ", 0), 0u) << r.err;
  r = run_command(frames() + " x.avi --no-such-flag");
  EXPECT_EQ(r.exit_code, 2);
  r = run_command(frames() + " x.avi --stride 0");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, RuntimeErrorsExitOneNamingTheFileAndLeaveNoOutput) {
  TempDir tmp;
  const auto r =
      run_command("cd " + tmp.path().string() + " && " + frames() + " missing.avi -o out.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "frames: error: missing.avi: no such file or folder\n");
  EXPECT_TRUE(gd::test::list_files(tmp.path()).empty());
}

TEST(Cli, FailureHalfwayRemovesTheOutput) {
  TempDir tmp;
  const std::string synth = gd::test::tool("synthclip").string();
  ASSERT_EQ(
      run_command(synth + " -q --frames 5 --size 64,48 -o " + (tmp / "seq").string()).exit_code, 0);
  std::ofstream(tmp / "seq/frame_00003.png", std::ios::trunc) << "broken";
  const auto r = run_command(frames() + " -q " + (tmp / "seq").string() + " --fps 50 --convert " +
                             (tmp / "copy.avi").string() + " -o " + (tmp / "stats.csv").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("frame_00003.png: frame 3: cannot decode"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "copy.avi"));
  EXPECT_FALSE(gd::test::has_partials(tmp.path()));
  EXPECT_FALSE(fs::exists(tmp / "stats.csv"));
}

TEST(Cli, ConfigFileSuppliesOptions) {
  TempDir tmp;
  const std::string synth = gd::test::tool("synthclip").string();
  ASSERT_EQ(
      run_command(synth + " -q --frames 3 --size 64,48 -o " + (tmp / "c.tif").string()).exit_code,
      0);
  std::ofstream(tmp / "cfg.toml") << "scale = 0.5\nfps = 20\nquiet = true\n";
  const auto r = run_command(frames() + " " + (tmp / "c.tif").string() + " --config " +
                             (tmp / "cfg.toml").string() + " -o " + (tmp / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // quiet came from the file
  const auto j = gd::read_json(tmp / "s.json");
  EXPECT_EQ(j["frames_read"], 3);
  EXPECT_EQ(j["calibration"]["mm_per_px"], 0.5);
  EXPECT_EQ(j["calibration"]["fps"], 20.0);
}

TEST(Cli, ProgressGoesToStderrInTenPercentSteps) {
  TempDir tmp;
  const std::string synth = gd::test::tool("synthclip").string();
  const auto r = run_command(synth + " --frames 20 --size 64,48 -o " + (tmp / "c.avi").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("synthclip: 50% (10/20)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ETA"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
