// The `zone` CLI as a user runs it (docs/zone.md): the output folder and its pictures, a rerun
// replacing its own output, bad inputs as one-line errors with their exit codes and nothing
// left under the output's name.
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_support.hpp"
#include "tests/tracking/zone_case.hpp"
#include "tracking/zone_table.hpp"

namespace {

namespace fs = std::filesystem;
using gd::tracking::test::make_zone_case;
using gd::tracking::test::ZoneCase;
using gd::tracking::test::ZoneCaseParams;

std::string zone_cmd(const ZoneCase& c, const fs::path& out, const std::string& extra = "") {
  return gd::test::tool("zone").string() + " -q --piv " + c.piv.string() + " --track " +
         c.track.string() + " -o " + out.string() + " " + extra;
}

int lines(const std::string& s) {
  int n = 0;
  for (char ch : s) n += ch == '\n';
  return n;
}

TEST(ZoneCli, WritesTheFolderWithPicturesAndReplacesItsOwnOutput) {
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 71;
  p.fields = 7;
  p.noise_px = 0.05;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  const fs::path out = tmp / "zone";
  auto r = gd::test::run_command(zone_cmd(c, out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("in 7 of 7 fields"), std::string::npos) << r.out;
  // Default pictures: four fields spread over the sequence, each a readable PNG larger than
  // the grid (drawn with axes and a colour bar).
  for (int k : {0, 2, 4, 6}) {
    const fs::path png = out / ("zone_field" + std::to_string(k) + ".png");
    ASSERT_TRUE(fs::exists(png)) << png;
    const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << png;
    EXPECT_GT(img.cols, 600);
  }
  const auto z = gd::tracking::read_zone_output(out);
  EXPECT_EQ(z.rows.size(), 7u);
  EXPECT_DOUBLE_EQ(z.threshold_mm_s, 5.0);
  // Again with other settings: the folder is zone's own, so it is replaced.
  r = gd::test::run_command(zone_cmd(c, out, "--threshold 8 --pictures 1,3 --smooth 3"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "zone_field1.png"));
  EXPECT_FALSE(fs::exists(out / "zone_field0.png"));
  EXPECT_DOUBLE_EQ(gd::tracking::read_zone_output(out).threshold_mm_s, 8.0);
  EXPECT_FALSE(gd::test::has_partials(tmp.path()));
}

TEST(ZoneCli, BadInputsAreOneLineErrorsWithNothingWritten) {
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 72;
  p.fields = 3;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  const fs::path out = tmp / "zone";
  const fs::path garbage = tmp / "garbage.h5";
  std::ofstream(garbage) << "not an HDF5 file\n";
  ZoneCase g = c;
  g.piv = garbage;
  struct Bad {
    std::string command, expect;
    int code;
  };
  const std::vector<Bad> cases = {
      {zone_cmd(g, out), garbage.string(), 1},
      {zone_cmd(c, out, "--repetition 2"), "--repetition", 2},
      {zone_cmd(c, out, "--pictures 1,x"), "--pictures", 2},
      {zone_cmd(c, out, "--pictures 9"), "--pictures", 2},
      {zone_cmd(c, out, "--smooth 2"), "--smooth", 2},
      {zone_cmd(c, out, "--threshold -1"), "--threshold", 2},
      {zone_cmd(c, c.track), "", 1},  // the output is an input
  };
  for (const Bad& b : cases) {
    const auto r = gd::test::run_command(b.command);
    EXPECT_EQ(r.exit_code, b.code) << b.command << "\n" << r.err;
    // One line; CLI11's own parse errors add a "Run with --help" line.
    const std::string first = r.err.substr(0, r.err.find('\n'));
    EXPECT_LE(lines(r.err), b.code == 1 ? 1 : 2) << b.command << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("zone: error: ", 0), 0u) << r.err;
    EXPECT_NE(first.find(b.expect), std::string::npos) << b.command << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << b.command;
    EXPECT_FALSE(gd::test::has_partials(tmp.path())) << b.command;
  }
}

// A field calibrated with a world map (MATPIV's worldco.mat: piv only) has no single scale,
// origin and y direction, which zone and validate need: both refuse it, naming the file.
TEST(ZoneCli, ZoneAndValidateRefuseAWorldMapField) {
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 73;
  p.fields = 3;
  p.world_map_piv = true;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  const fs::path out = tmp / "out";
  const std::string validate = gd::test::tool("validate").string() + " -q --simulation " +
                               c.track.string() + " --simulation-piv " + c.piv.string() +
                               " --experiment " + c.track.string() + " --experiment-piv " +
                               c.piv.string() + " -o " + out.string();
  for (const std::string& command : {zone_cmd(c, out), validate}) {
    const auto r = gd::test::run_command(command);
    EXPECT_EQ(r.exit_code, 1) << command << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.piv.string() + ": calibrated with a world map"), std::string::npos)
        << command << "\n"
        << r.err;
    EXPECT_FALSE(fs::exists(out)) << command;
    EXPECT_FALSE(gd::test::has_partials(tmp.path())) << command;
  }
}

}  // namespace
