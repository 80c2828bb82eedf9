#include "core/calibration.hpp"
#include "core/calibration_options.hpp"

#include <cmath>
#include <fstream>
#include <random>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/mat_file.hpp"
#include "tests/support/test_support.hpp"

namespace {

using gd::test::TempDir;

TEST(Calibration, ImageToMillimetresBothYDirections) {
  gd::Calibration c;
  c.mm_per_px = 0.5;
  c.fps = 50;
  c.origin_px = {10, 100};
  EXPECT_EQ(c.to_mm({30, 60}), cv::Point2d(10, -20));
  c.y_up = true;
  EXPECT_EQ(c.to_mm({30, 60}), cv::Point2d(10, 20));
  // 2 px/frame down in the image at 50 Hz and 0.5 mm/px = 50 mm/s downwards, i.e. -50 with y up.
  EXPECT_EQ(c.velocity_mm_s({1, 2}), cv::Point2d(25, -50));
  EXPECT_DOUBLE_EQ(c.time_s(25), 0.5);
}

TEST(Calibration, UnknownScaleGivesNaN) {
  gd::Calibration c;
  EXPECT_TRUE(std::isnan(c.to_mm({1, 1}).x));
  EXPECT_TRUE(std::isnan(c.time_s(3)));
}

TEST(Calibration, TomlFileAndFlagOverrides) {
  TempDir tmp;
  std::ofstream(tmp / "cal.toml")
      << "[calibration]\nmm_per_px = 0.39\nfps = 50\norigin_px = [0, 1024]\n"
         "y_direction = \"up\"\n";
  const auto c = gd::Calibration::from_toml((tmp / "cal.toml").string());
  EXPECT_DOUBLE_EQ(c.mm_per_px, 0.39);
  EXPECT_TRUE(c.y_up);
  EXPECT_EQ(c.origin_px, cv::Point2d(0, 1024));

  CLI::App app;
  gd::CalibrationOptions opt;
  opt.add_to(app);
  const std::string file = (tmp / "cal.toml").string();
  std::vector<std::string> args{"--fps", "130", "--calibration", file};
  std::reverse(args.begin(), args.end());
  app.parse(args);
  const auto r = opt.resolve();
  EXPECT_DOUBLE_EQ(r.fps, 130);
  EXPECT_DOUBLE_EQ(r.mm_per_px, 0.39);
}

// Footage's calibration sidecar (clip.avi.calibration.toml, frames.calibration.toml): written as
// Calibration::from_toml reads it, used when no calibration is given, overridden by flags and by
// --calibration; the tools read it (frames here; sim render writes it: RenderCli tests).
TEST(Calibration, TheFootagesSidecarStandsInWhenNoCalibrationIsGiven) {
  EXPECT_EQ(gd::calibration_sidecar("a/clip.avi"), "a/clip.avi.calibration.toml");
  EXPECT_EQ(gd::calibration_sidecar("a/frames/"), "a/frames.calibration.toml");
  TempDir tmp;
  gd::Calibration c;
  c.mm_per_px = 0.13;
  c.fps = 50;
  c.origin_px = {12.5, 300};
  c.y_up = true;
  const std::string side = gd::calibration_sidecar((tmp / "clip.avi").string());
  gd::write_calibration_sidecar(side, c);
  const auto back = gd::Calibration::from_toml(side);
  EXPECT_DOUBLE_EQ(back.mm_per_px, 0.13);
  EXPECT_DOUBLE_EQ(back.fps, 50);
  EXPECT_EQ(back.origin_px, cv::Point2d(12.5, 300));
  EXPECT_TRUE(back.y_up);
  auto resolve = [&](std::vector<std::string> args) {
    CLI::App app;
    gd::CalibrationOptions opt;
    opt.add_to(app);
    std::reverse(args.begin(), args.end());
    app.parse(args);
    return opt.resolve((tmp / "clip.avi").string());
  };
  EXPECT_DOUBLE_EQ(resolve({}).mm_per_px, 0.13);
  EXPECT_DOUBLE_EQ(resolve({}).fps, 50);
  EXPECT_DOUBLE_EQ(resolve({"--scale", "0.2"}).mm_per_px, 0.2);  // a flag wins
  EXPECT_DOUBLE_EQ(resolve({"--scale", "0.2"}).fps, 50);
  std::ofstream(tmp / "own.toml") << "mm_per_px = 0.5\n";
  EXPECT_DOUBLE_EQ(resolve({"--calibration", (tmp / "own.toml").string()}).mm_per_px, 0.5);
  EXPECT_FALSE(resolve({"--calibration", (tmp / "own.toml").string()}).has_fps());
  // No sidecar: nothing known.
  CLI::App app;
  gd::CalibrationOptions opt;
  opt.add_to(app);
  app.parse(std::vector<std::string>{});
  EXPECT_FALSE(opt.resolve((tmp / "other.avi").string()).has_scale());
}

TEST(Calibration, BadFilesNameTheKey) {
  TempDir tmp;
  std::ofstream(tmp / "a.toml") << "mm_per_px = 0.3\nframerate = 50\n";
  try {
    gd::Calibration::from_toml((tmp / "a.toml").string());
    FAIL();
  } catch (const gd::Error& e) {
    EXPECT_NE(e.where().find("framerate"), std::string::npos);
    EXPECT_NE(e.reason().find("unknown key"), std::string::npos);
  }
  std::ofstream(tmp / "b.toml") << "mm_per_px = -1\n";
  EXPECT_THROW(gd::Calibration::from_toml((tmp / "b.toml").string()), gd::Error);
  std::ofstream(tmp / "c.toml") << "mm_per_px = = 3\n";
  try {
    gd::Calibration::from_toml((tmp / "c.toml").string());
    FAIL();
  } catch (const gd::Error& e) {
    EXPECT_NE(e.reason().find("line 1"), std::string::npos) << e.what();
  }
}

// Issue 9: non-finite values are errors naming the key (`fps = inf` used to pass `> 0`).
TEST(Calibration, NonFiniteValuesAreRejected) {
  TempDir tmp;
  const char* cases[][2] = {{"fps = inf\n", "fps"},
                            {"fps = nan\n", "fps"},
                            {"mm_per_px = inf\n", "mm_per_px"},
                            {"origin_px = [nan, 3]\n", "origin_px"},
                            {"origin_px = [1, -inf]\n", "origin_px"}};
  for (const auto& c : cases) {
    std::ofstream(tmp / "n.toml") << c[0];
    try {
      gd::Calibration::from_toml((tmp / "n.toml").string());
      ADD_FAILURE() << c[0] << " was accepted";
    } catch (const gd::Error& e) {
      EXPECT_NE(e.where().find(c[1]), std::string::npos) << e.what();
      EXPECT_NE(e.reason().find("finite"), std::string::npos) << e.what();
    }
  }
}

// MATPIV's worldco.mat (`comap`, 1-based pixels) as a world map, written here by its documented
// layout at seeded random coefficients: our 0-based pixel (x, y) is MATPIV's (x + 1, y + 1).
TEST(Calibration, MatpivWorldcoIsAWorldMapInMillimetres) {
  TempDir tmp;
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> off(-30, 30), slope(0.05, 0.2), shear(-0.01, 0.01);
  for (int trial = 0; trial < 4; ++trial) {
    // Column-major 3×2: xw's constant, x and y coefficients, then yw's.
    const std::vector<double> comap{off(rng), slope(rng), shear(rng),
                                    off(rng), shear(rng), -slope(rng)};
    {
      gd::MatWriter w(tmp / "worldco.mat", gd::MatVersion::V5);
      w.write("comap", comap, {3, 2});
      w.commit();
    }
    const auto c = gd::Calibration::from_matpiv_worldco((tmp / "worldco.mat").string(), 10.0);
    ASSERT_TRUE(c.world_map.has_value());
    for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(100, 7), cv::Point2d(13.5, 400)}) {
      const double X = p.x + 1, Y = p.y + 1;  // MATPIV's pixel
      const cv::Point2d w = c.to_mm(p);
      EXPECT_NEAR(w.x, 10 * (comap[0] + comap[1] * X + comap[2] * Y), 1e-9);
      EXPECT_NEAR(w.y, 10 * (comap[3] + comap[4] * X + comap[5] * Y), 1e-9);
    }
    // Velocities: the linear part only, times the frame rate.
    gd::Calibration v = c;
    v.fps = 25;
    const cv::Point2d vel = v.velocity_mm_s({2, -1});
    EXPECT_NEAR(vel.x, 25 * 10 * (2 * comap[1] - comap[2]), 1e-9);
    EXPECT_NEAR(vel.y, 25 * 10 * (2 * comap[4] - comap[5]), 1e-9);
    EXPECT_NEAR(c.mm_per_px, 10 * std::sqrt(std::abs(comap[1] * comap[5] - comap[2] * comap[4])),
                1e-12);
    // Outputs carry it (JSON) and readers get it back; other tools refuse it.
    const auto back = gd::Calibration::from_json(c.to_json(), "test");
    EXPECT_EQ(back.world_map, c.world_map);
    EXPECT_THROW(back.require_similarity("field.h5"), gd::Error);
    EXPECT_NO_THROW(gd::Calibration{}.require_similarity("field.h5"));
  }
  // Not a worldco.mat: named.
  {
    gd::MatWriter w(tmp / "other.mat", gd::MatVersion::V5);
    w.write("comap", std::vector<double>(4, 1.0), {2, 2});
    w.commit();
  }
  try {
    (void)gd::Calibration::from_matpiv_worldco((tmp / "other.mat").string(), 10.0);
    ADD_FAILURE() << "a 2×2 comap was accepted";
  } catch (const gd::Error& e) {
    EXPECT_NE(e.where().find("comap"), std::string::npos) << e.what();
  }
}

}  // namespace
