// The data-safety promises as a user meets them on the command line (docs/architecture.md,
// Safety of your data): refused outputs leave everything as it was, a --config typo is an error
// in every tool, an interrupted tool removes its partials, and an output may not be an input.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::run_command;
using gd::test::TempDir;

std::string bin(const char* t) {
  return gd::test::tool(t).string();
}

std::string in_dir(const TempDir& tmp, const std::string& cmd) {
  return "cd '" + tmp.path().string() + "' && " + cmd;
}

// A small clip with a known shift, for the tools to chew on.
void make_pair(const TempDir& tmp) {
  const auto r =
      run_command(in_dir(tmp, bin("synthclip") + " -q --frames 2 --size 128,128 -o pair/"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(CliSafety, EveryToolRejectsAConfigTypoNamingTheKey) {
  TempDir tmp;
  std::ofstream(tmp / "typo.toml") << "quite = true\n";
  std::ofstream(tmp / "junk.toml") << "this is = = not toml\n";
  for (const char* t : {"frames", "synthclip", "piv", "track", "sim", "validate"}) {
    auto r = run_command(in_dir(tmp, bin(t) + " --config typo.toml x"));
    EXPECT_EQ(r.exit_code, 2) << t << ": " << r.err;
    EXPECT_NE(r.err.find("typo.toml: quite: unknown option (did you mean 'quiet'?)"),
              std::string::npos)
        << t << ": " << r.err;
    r = run_command(in_dir(tmp, bin(t) + " --config junk.toml x"));
    EXPECT_EQ(r.exit_code, 2) << t << ": " << r.err;
    EXPECT_NE(r.err.find("junk.toml: line 1"), std::string::npos) << t << ": " << r.err;
  }
}

// A mistyped flag gets "did you mean" as a mistyped --config key does, in every tool and in a
// subcommand; the usage line names the tool, not the path it was started by.
TEST(CliSafety, EveryToolSuggestsTheFlagAndNamesItselfInItsUsage) {
  TempDir tmp;
  struct Case {
    std::string tool, args, suggestion;
  };
  const std::vector<Case> cases{
      {"frames", "x --quite", "--quiet"},
      {"synthclip", "-o c.avi --frame 3", "--frames"},
      {"piv", "a.png b.png -o f.h5 --windws 64,32", "--windows"},
      {"track", "c.avi -o t --scal 0.2", "--scale"},
      {"zone", "t --pivv f.h5 -o z", "--piv"},
      {"sim", "check ci --no-estimat", "--no-estimate"},
      {"sim", "umf ci -o u.csv --u-maxx 1.2", "--u-max"},
      {"validate", "t -o r --paperr fig1", "--paper"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(in_dir(tmp, bin(c.tool.c_str()) + " " + c.args));
    EXPECT_EQ(r.exit_code, 2) << c.tool << ": " << r.err;
    EXPECT_NE(r.err.find("(did you mean '" + c.suggestion + "'?)"), std::string::npos)
        << c.tool << " " << c.args << ": " << r.err;
  }
  for (const char* t : {"frames", "synthclip", "piv", "track", "zone", "sim", "validate"}) {
    const auto r = run_command(bin(t) + " --help");
    EXPECT_NE(r.out.find(std::string("Usage: ") + t + " "), std::string::npos) << t << r.out;
  }
  EXPECT_NE(run_command(bin("sim") + " umf --help").out.find("Usage: sim umf "), std::string::npos);
  EXPECT_EQ(gd::test::list_files(tmp.path()), std::vector<std::string>{});
}

// One vocabulary: the renamed flags (piv --count → --pairs, track --background →
// --background-image, synthclip --mm-per-px → --scale, sim render --size WxH → W,H) still work
// for one release, each with a one-line note; the new names give no note.
TEST(CliSafety, OldFlagSpellingsStillWorkWithANote) {
  TempDir tmp;
  make_pair(tmp);
  struct Case {
    std::string cmd, note;
  };
  const std::vector<Case> cases{
      {bin("piv") + " pair/ -q -o old.h5 --count 1", "piv: note: --count is now --pairs"},
      {bin("piv") + " pair/ -q -o new.h5 --pairs 1", ""},
      {bin("synthclip") + " -q --droplet split --frames 2 --mm-per-px 0.4 -o d1.avi",
       "synthclip: note: --mm-per-px is now --scale"},
      {bin("synthclip") + " -q --droplet split --frames 2 --scale 0.4 -o d2.avi", ""},
  };
  for (const auto& c : cases) {
    const auto r = run_command(in_dir(tmp, c.cmd));
    EXPECT_EQ(r.exit_code, 0) << c.cmd << ": " << r.err;
    if (c.note.empty())
      EXPECT_EQ(r.err.find("note:"), std::string::npos) << c.cmd << ": " << r.err;
    else
      EXPECT_NE(r.err.find(c.note), std::string::npos) << c.cmd << ": " << r.err;
  }
  // track's background image under its old name: the note, and the option still read (a
  // missing file is refused as before).
  const auto t = run_command(
      in_dir(tmp, bin("track") + " d2.avi -q -o t --scale 0.4 --background no_such.png"));
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_NE(t.err.find("no_such.png"), std::string::npos) << t.err;
  const auto tn = run_command(
      in_dir(tmp, bin("track") + " d2.avi -q -o t --scale 0.4 --background-image no_such.png"));
  EXPECT_NE(tn.err.find("no_such.png"), std::string::npos) << tn.err;
}

TEST(CliSafety, FolderOutputsNeverDeleteWhatTheToolDidNotWrite) {
  TempDir tmp;
  make_pair(tmp);
  fs::create_directory(tmp / "notes");
  std::ofstream(tmp / "notes/thesis.tex") << "years";
  std::ofstream(tmp / "file.txt") << "keep";
  const std::vector<std::string> cmds = {
      bin("synthclip") + " -q --frames 2 --size 64,64 -o notes/",
      bin("synthclip") + " -q --frames 2 --size 64,64 -o file.txt/",
      bin("synthclip") + " -q --frames 2 --size 64,64 -o .",
      bin("frames") + " -q pair --convert notes/",
      bin("frames") + " -q pair --convert .",
      bin("frames") + " -q pair --convert pair/",
      bin("track") + " -q pair --scale 0.4 --fps 50 -o notes",
      bin("track") + " -q pair --scale 0.4 --fps 50 -o .",
      bin("track") + " -q pair --scale 0.4 --fps 50 -o ..",
      bin("track") + " -q pair --scale 0.4 --fps 50 -o pair",
      bin("track") + " -q pair --scale 0.4 --fps 50 -o file.txt",
  };
  const auto before = gd::test::list_files(tmp.path());
  for (const auto& c : cmds) {
    const auto r = run_command(in_dir(tmp, c));
    EXPECT_NE(r.exit_code, 0) << c;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << c << ": " << r.err;
    EXPECT_EQ(gd::test::list_files(tmp.path()), before) << c;
  }
  std::ifstream f(tmp / "notes/thesis.tex");
  std::string s;
  f >> s;
  EXPECT_EQ(s, "years");
}

TEST(CliSafety, AnOutputThatIsAnInputOrGivenTwiceIsRefusedBeforeWork) {
  TempDir tmp;
  make_pair(tmp);
  const auto before = gd::test::list_files(tmp.path());
  const auto size0 = fs::file_size(tmp / "pair/frame_00000.png");
  for (const std::string& c :
       {bin("piv") +
            " -q pair/frame_00000.png pair/frame_00001.png -o f.h5 --plot pair/frame_00000.png",
        bin("piv") + " -q pair/frame_00000.png pair/frame_00001.png -o f.csv --csv f.csv",
        bin("piv") + " -q pair/frame_00000.png pair/frame_00001.png -o f.h5 -o ./f.h5",
        bin("frames") + " -q pair -o s.csv -o s.csv"}) {
    const auto r = run_command(in_dir(tmp, c));
    EXPECT_NE(r.exit_code, 0) << c;
    EXPECT_TRUE(r.err.find("input") != std::string::npos ||
                r.err.find("twice") != std::string::npos)
        << c << ": " << r.err;
    EXPECT_EQ(gd::test::list_files(tmp.path()), before) << c;
  }
  EXPECT_EQ(fs::file_size(tmp / "pair/frame_00000.png"), size0);
}

TEST(CliSafety, SeveralOutputsLandTogetherOrNotAtAll) {
  TempDir tmp;
  make_pair(tmp);
  fs::create_directory(tmp / "taken.h5");
  const auto r = run_command(in_dir(
      tmp, bin("piv") + " -q pair/frame_00000.png pair/frame_00001.png -o ok.h5 -o taken.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(tmp / "ok.h5")) << r.err;
}

TEST(CliSafety, FramesRefusesToInventAFrameRateForAVideo) {
  TempDir tmp;
  make_pair(tmp);
  auto r = run_command(in_dir(tmp, bin("frames") + " -q pair --convert clip.mp4"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--fps"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "clip.mp4"));
  r = run_command(in_dir(tmp, bin("frames") + " -q pair --fps 50 --convert clip.avi"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CliSafety, RangeErrorsReadWell) {
  TempDir tmp;
  for (const std::string v : {"-1", "0", "nan", "inf", "abc"}) {
    const auto r = run_command(in_dir(tmp, bin("frames") + " x.avi --scale " + v));
    EXPECT_EQ(r.exit_code, 2) << v << ": " << r.err;
    EXPECT_NE(r.err.find("must be"), std::string::npos) << v << ": " << r.err;
    EXPECT_EQ(r.err.find("1.79769"), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 300u) << r.err;
  }
}

// SIGTERM / SIGINT in the middle of a run: partials and locks are removed, exit 128 + signal.
TEST(CliSafety, InterruptedToolsLeaveNothingBehind) {
  TempDir tmp;
  auto r = run_command(
      in_dir(tmp, bin("synthclip") + " -q --frames 120 --size 512,512 --field vortex -o clip.avi"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int sig : {SIGTERM, SIGINT}) {
    const auto before = gd::test::list_files(tmp.path());
    const std::string cmd = bin("piv") + " -q clip.avi -o field.h5 --csv field.csv";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::setpgid(0, 0);
      ::execl("/bin/sh", "sh", "-c", ("cd '" + tmp.path().string() + "' && exec " + cmd).c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait until it is working (its partials exist), then interrupt it; up to 300 s, so that a
    // loaded machine's slow start is waited for.
    bool working = false;
    for (int i = 0; i < 60000 && !working; ++i) {
      for (const auto& e : fs::directory_iterator(tmp.path()))
        working = working || e.path().filename().string().find(".partial-") != std::string::npos;
      if (!working) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(working);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_EQ(gd::test::list_files(tmp.path()), before) << "signal " << sig;
  }
}

}  // namespace
