// frames --sheet: which frames a contact sheet shows, that each tile is its frame, and bad
// sheet names refused before any frame is read; frames --each: separate footage, one folder each.
#include <fstream>
#include <tuple>

#include <opencv2/core.hpp>

#include "core/contact_sheet.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/image_file.hpp"
#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::run_command;

TEST(ContactSheet, PicksAreEvenlySpacedFromFirstToLast) {
  EXPECT_EQ(gd::sheet_picks(10, 4), (std::vector<long>{0, 3, 6, 9}));
  EXPECT_EQ(gd::sheet_picks(21, 5), (std::vector<long>{0, 5, 10, 15, 20}));
  EXPECT_EQ(gd::sheet_picks(3, 12), (std::vector<long>{0, 1, 2}));
  EXPECT_EQ(gd::sheet_picks(7, 1), (std::vector<long>{0}));
  EXPECT_TRUE(gd::sheet_picks(0, 4).empty());
}

TEST(ContactSheet, EachTileIsItsFrame) {
  gd::test::TempDir tmp;
  const fs::path clip = tmp / "grey.avi";
  {
    gd::FrameSinkOptions o;
    o.fps = 10;
    auto sink = gd::create_frame_sink(clip, o);
    // Frame k is uniformly 10 + 5k: a tile's mean names the frame it shows.
    for (int k = 0; k < 21; ++k) sink->write(cv::Mat(48, 64, CV_8U, cv::Scalar(10 + 5 * k)));
    sink->commit();
  }
  const fs::path png = tmp / "look.png";
  const auto r =
      run_command(gd::test::tool("frames").string() + " -q " + clip.string() + " --sheet " +
                  png.string() + " --sheet-frames 5 --sheet-columns 3 --sheet-width 200");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat sheet = gd::read_image(png.string()).image;
  // Tiles 64 px wide (never enlarged), 3 to a row, 2 rows, 8 px margins, 20 px labels, a title.
  ASSERT_EQ(sheet.cols, 3 * (64 + 8) + 8);
  ASSERT_EQ(sheet.rows, 26 + 2 * (48 + 20 + 8) + 8);
  const std::vector<long> frames = {0, 5, 10, 15, 20};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int row = static_cast<int>(i) / 3, col = static_cast<int>(i) % 3;
    const cv::Rect tile(8 + col * 72, 26 + row * 76, 64, 48);
    const cv::Scalar m = cv::mean(sheet(tile));
    EXPECT_NEAR(m[0], 10.0 + 5.0 * static_cast<double>(frames[i]), 0.5) << "tile " << i;
  }
}

TEST(ContactSheet, ASheetThatIsNoPngIsRefusedAndNothingIsWritten) {
  gd::test::TempDir tmp;
  const std::string synth = gd::test::tool("synthclip").string();
  ASSERT_EQ(
      run_command(synth + " -q --frames 3 --size 64,48 -o " + (tmp / "c.tif").string()).exit_code,
      0);
  const auto r =
      run_command(gd::test::tool("frames").string() + " -q " + (tmp / "c.tif").string() +
                  " --sheet " + (tmp / "s.jpg").string() + " -o " + (tmp / "stats.csv").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("s.jpg: a contact sheet is a .png"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "s.jpg"));
  EXPECT_FALSE(fs::exists(tmp / "stats.csv"));
}

// Lab-files issue item 5: `frames --each` inspects several inputs as separate footage, each with
// its own frame count and frame rate, into OUT/<name>/ (summary.json, frames.csv, the sheet); a
// broken input is named, the others are written (exit 1).
TEST(FramesCli, EachInspectsSeparateFootageIntoItsOwnFolder) {
  gd::test::TempDir tmp;
  const std::string synth = gd::test::tool("synthclip").string();
  for (const auto& [name, frames, fps] : {std::tuple{"a.avi", 3, 25}, std::tuple{"b.avi", 5, 60}})
    ASSERT_EQ(run_command(synth + " -q --frames " + std::to_string(frames) + " --fps " +
                          std::to_string(fps) + " --size 64,48 -o " + (tmp / name).string())
                  .exit_code,
              0);
  std::ofstream(tmp / "c.avi") << "not a video\n";
  const auto r = run_command(gd::test::tool("frames").string() + " -q " + (tmp / "a.avi").string() +
                             " " + (tmp / "b.avi").string() + " " + (tmp / "c.avi").string() +
                             " --each -o " + (tmp / "out").string() + " --sheet look.png");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("1 of 3 inputs failed (" + (tmp / "c.avi").string()), std::string::npos)
      << r.err;
  for (const auto& [name, frames, fps] : {std::tuple{"a", 3, 25}, std::tuple{"b", 5, 60}}) {
    const fs::path dir = tmp / "out" / name;
    ASSERT_TRUE(fs::exists(dir / "summary.json")) << dir;
    EXPECT_TRUE(fs::exists(dir / "frames.csv")) << dir;
    EXPECT_TRUE(fs::exists(dir / "look.png")) << dir;
    const auto j = gd::read_json(dir / "summary.json");
    EXPECT_EQ(j["frames_read"].get<int>(), frames) << dir;
    EXPECT_DOUBLE_EQ(j["calibration"]["fps"].get<double>(), fps) << dir;
  }
  EXPECT_FALSE(fs::exists(tmp / "out" / "c"));
  EXPECT_FALSE(gd::test::has_partials(tmp.path()));
}

}  // namespace
