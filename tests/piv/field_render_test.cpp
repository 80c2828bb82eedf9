// Overlay annotations (piv/field_render.hpp): time stamp, colour bar of the speed scale and a
// reference arrow whose label is the longest arrow's speed, in mm/s when calibrated.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "piv/field_render.hpp"

namespace gd::piv {
namespace {

VectorField uniform(int nx, int ny, double u, double v) {
  std::vector<double> x, y;
  for (int i = 0; i < nx; ++i) x.push_back(15.5 + 16 * i);
  for (int j = 0; j < ny; ++j) y.push_back(15.5 + 16 * j);
  VectorField f(x, y);
  for (std::size_t k = 0; k < f.size(); ++k) {
    f.u[k] = u * (1 + 0.01 * static_cast<double>(k % 7));
    f.v[k] = v;
    f.flag[k] = VectorFlag::Valid;
  }
  return f;
}

TEST(FieldRender, TimeStampAndReferenceArrow) {
  VectorField f = uniform(10, 8, 3.0, 4.0);
  f.frame_a = 10;
  f.frame_b = 15;
  f.averaged = 3;
  EXPECT_EQ(overlay_time_stamp(f), "frames 10-15 (3 fields)");
  double len = 0;
  // The field's speeds run from 5 to 5.19 px/frame; the reference is their 95th percentile.
  const double umax = std::hypot(3.0 * 1.06, 4.0), umin = 5.0;
  EXPECT_GT(arrow_reference(f, &len), umin + 0.8 * (umax - umin));
  EXPECT_LE(arrow_reference(f, &len), umax);
  EXPECT_EQ(len, 16.0);
  // A few outliers (a vector beside a mask, freeboard noise: 4 of 80 at 100×) set neither the
  // reference arrow nor the colour scale.
  VectorField o = f;
  for (std::size_t k : {3u, 17u, 40u, 66u}) o.u[k] = 300;
  EXPECT_LE(arrow_reference(o, &len), umax);
  EXPECT_LE(robust_display_speed(o), umax);
  EXPECT_GT(max_display_speed(o), 299);
  f.calibration.fps = 50;
  f.calibration.mm_per_px = 0.2;
  EXPECT_EQ(overlay_time_stamp(f), "t = 0.250 s   frames 10-15 (3 fields)");
  EXPECT_NEAR(arrow_reference(f, &len) / (0.2 * 50), robust_display_speed(f) / (0.2 * 50), 1e-9);
  VectorField none(f.x, f.y);  // no vector with a value
  EXPECT_EQ(arrow_reference(none, &len), 0.0);
}

TEST(FieldRender, AnnotationDrawsBarStampAndArrow) {
  for (const cv::Size size : {cv::Size(320, 256), cv::Size(1280, 960)}) {
    const VectorField f = uniform(size.width / 16 - 1, size.height / 16 - 1, 2.0, 0.0);
    const cv::Mat grey(size, CV_8U, cv::Scalar(40));
    const cv::Mat plain = render_overlay(grey, f, 3.0);
    cv::Mat annotated = plain.clone();
    annotate_overlay(annotated, f, 3.0);
    const auto changed = [&](cv::Rect r) {
      cv::Mat d;
      cv::absdiff(plain(r), annotated(r), d);
      return cv::countNonZero(d.reshape(1)) > 0;
    };
    const int w = size.width, h = size.height;
    EXPECT_TRUE(changed({0, 0, w / 2, h / 10})) << "time stamp, top left";
    EXPECT_TRUE(changed({0, h - h / 10, w / 3, h / 10})) << "reference arrow, bottom left";
    EXPECT_TRUE(changed({w - w / 4, 0, w / 4, h / 2})) << "colour bar, right";
    EXPECT_FALSE(changed({w / 3, h / 2, w / 4, h / 4})) << "the middle stays as it was";
    // The bar runs from the map's top colour (yellow: high red and green, low blue) at its
    // top to its bottom colour (dark purple) at its bottom.
    int top_y = -1, bottom_y = -1, bar_x = -1;
    for (int x = w - 1; x >= w - w / 4 && bar_x < 0; --x)
      for (int y = 0; y < h / 2; ++y) {
        const cv::Vec3b c = annotated.at<cv::Vec3b>(y, x);
        if (c[2] > 230 && c[1] > 210 && c[0] < 80) {
          bar_x = x;
          top_y = y;
          break;
        }
      }
    ASSERT_GE(bar_x, 0) << "no yellow bar top";
    for (int y = top_y; y < h; ++y) {
      const cv::Vec3b c = annotated.at<cv::Vec3b>(y, bar_x);
      if (c[2] < 90 && c[1] < 20 && c[0] > 60) bottom_y = y;
    }
    EXPECT_GT(bottom_y, top_y + h / 4) << "no purple bar bottom below the top";
  }
}

}  // namespace
}  // namespace gd::piv
