// The 20 real BeadTracking frames open as one sequence, and with the calibration of their
// SOURCE.md every output records it.
#include <fstream>

#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

#include "core/frame_source.hpp"
#include "core/h5_file.hpp"
#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"

namespace {

constexpr const char* kFrames = "granular/beadtracking_bedload_black_transparent/frames";

TEST(RealFrames, TwentyTiffsOpenAsOneSequence) {
  GD_REQUIRE_REAL(dir, kFrames);
  auto src = gd::open_frames(dir.string(), {130.0});
  EXPECT_EQ(src->size(), 20);
  EXPECT_EQ(src->frame_size(), cv::Size(1280, 320));
  EXPECT_EQ(src->depth(), CV_8U);
  long n = 0;
  while (auto f = src->next()) {
    EXPECT_EQ(f->index, n);
    EXPECT_NEAR(f->time_s, n / 130.0, 1e-12);
    ++n;
  }
  EXPECT_EQ(n, 20);
  // The pattern form of the same sequence selects the same files in the same order.
  auto pat = gd::open_frames((dir / "BaumerBim10MegaAmont0507Image%05d.tif").string());
  EXPECT_EQ(pat->size(), 20);
  EXPECT_EQ(cv::norm(pat->at(19).image, src->at(19).image, cv::NORM_INF), 0.0);
}

TEST(RealFrames, EveryOutputRecordsTheCalibration) {
  GD_REQUIRE_REAL(dir, kFrames);
  gd::test::TempDir tmp;
  const auto r =
      gd::test::run_command(gd::test::tool("frames").string() + " -q " + dir.string() +
                            " --scale 0.2056 --fps 130 -o " + (tmp / "s.json").string() + " -o " +
                            (tmp / "s.csv").string() + " -o " + (tmp / "s.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = gd::read_json(tmp / "s.json");
  EXPECT_EQ(j["frames_read"], 20);
  EXPECT_DOUBLE_EQ(j["provenance"]["calibration"]["mm_per_px"].get<double>(), 0.2056);
  EXPECT_DOUBLE_EQ(j["provenance"]["calibration"]["fps"].get<double>(), 130.0);
  EXPECT_NEAR(j["field_of_view_mm"][0].get<double>(), 1280 * 0.2056, 1e-9);

  std::ifstream csv(tmp / "s.csv");
  std::string line, all;
  while (std::getline(csv, line)) all += line + "\n";
  EXPECT_NE(all.find("# calibration: mm_per_px=0.205600 fps=130.000000"), std::string::npos) << all;
  EXPECT_NE(all.find("\n19,0.14615384615384616,"), std::string::npos) << all;  // t = 19/130 s

  gd::H5Reader h5(tmp / "s.h5");
  EXPECT_DOUBLE_EQ(h5.number_attribute("/", gd::kAttrMmPerPx), 0.2056);
  EXPECT_DOUBLE_EQ(h5.number_attribute("/", gd::kAttrFps), 130.0);
  EXPECT_NE(h5.string_attribute("/", gd::kAttrCommand).find("--scale 0.2056 --fps 130"),
            std::string::npos);
  EXPECT_EQ(h5.read<double>("t").size(), 20u);
}

}  // namespace
