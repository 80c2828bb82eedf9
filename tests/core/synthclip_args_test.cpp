// Issue 9, defect 8 and synthclip's ranges: every bad argument is refused before anything is
// rendered or written, fast, with the option named.

#include <gtest/gtest.h>

#include "tests/support/test_support.hpp"

namespace {

using gd::test::TempDir;

TEST(SynthclipArgs, BadValuesAreRefusedAtOnceNamingTheOption) {
  TempDir tmp;
  const std::string synth = gd::test::tool("synthclip").string();
  const std::string out = " -q -o " + (tmp / "clip.avi").string();
  const std::string truth = " --truth " + (tmp / "t.csv").string();
  struct Case {
    std::string args, option;
  };
  const std::vector<Case> cases = {
      {"--grid 0" + truth, "--grid"},  // used to write rows forever
      {"--grid -4" + truth, "--grid"},
      {"--grid 0", "--grid"},
      {"--size 20000,20000", "--size"},  // used to render for a minute, then fail
      {"--size 8,8", "--size"},
      {"--size 100.5,100", "--size"},
      {"--size inf,100", "--size"},
      {"--ppp 1e9", "--ppp"},  // used to be a bare bad_alloc
      {"--ppp -0.1", "--ppp"},
      {"--ppp nan", "--ppp"},
      {"--diameter 0", "--diameter"},
      {"--noise -1", "--noise"},
      {"--fps 0", "--fps"},
      {"--fps inf", "--fps"},
      {"--shift 1,nan", "--shift"},
      {"--field vortex --core 0", "--core"},
      {"--droplet split --mm-per-px -1", "--scale"},
      {"--droplet split --size 30000,100", "--size"},
  };
  for (const auto& c : cases) {
    // `timeout`: a regression to the endless grid must fail the test (exit 124), not hang it.
    const auto r = gd::test::run_command("timeout 60 " + synth + " " + c.args + out);
    EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("synthclip: error: " + c.option + ": "), std::string::npos)
        << c.args << ": " << r.err;
    EXPECT_LT(r.err.size(), 300u) << r.err;
    EXPECT_TRUE(gd::test::list_files(tmp.path()).empty()) << c.args;
  }
  // The ranges admit what the README and the tests use.
  const auto ok =
      gd::test::run_command(synth + " --frames 2 --size 64,48 --ppp 0.05 --grid 8" + truth + out);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
