// Small pieces of the tracker: the bottom profile and leading edges (SM S1), the splitting
// angle, the velocities of the edges, averaging repetitions, settings.
#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/leading_edges.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/edge_velocity.hpp"
#include "tracking/repetition_average.hpp"
#include "tracking/settings.hpp"
#include "tracking/splitting_angle.hpp"

namespace {

using namespace gd;
using namespace gd::tracking;

cv::Mat labels_with(const std::vector<std::pair<cv::Rect, int>>& rects, cv::Size size = {100, 60}) {
  cv::Mat m(size, CV_32S, cv::Scalar(0));
  for (const auto& [r, l] : rects) m(r).setTo(l);
  return m;
}

TEST(LeadingEdges, AnchoredSlicesCountFromTheOutermostColumn) {
  // A droplet over columns 13..72 whose bottom steps down towards the middle.
  cv::Mat lab = labels_with({{{13, 10, 60, 10}, 1}, {{20, 10, 46, 20}, 1}});
  const BottomProfile p = bottom_profile(lab, {1});
  EXPECT_EQ(p.column_bottom[12], -1);
  EXPECT_EQ(p.column_bottom[13], 19);
  EXPECT_EQ(p.column_bottom[30], 29);
  const EdgePair e = leading_edges(p, 5, 2, SliceGrid::Anchored);
  // Left: slices [13,17], [18,22], [23,27] -> the third; its lowest pixel is row 29.
  EXPECT_DOUBLE_EQ(e.left.px.x, 25.0);
  EXPECT_DOUBLE_EQ(e.left.px.y, 29.0);
  // Right: [68,72], [63,67], [58,62].
  EXPECT_DOUBLE_EQ(e.right.px.x, 60.0);
  EXPECT_DOUBLE_EQ(e.right.px.y, 29.0);
  EXPECT_FALSE(e.narrow);
  // Inset 0: the outermost slices; [13,17] holds only the shallow part.
  const EdgePair o = leading_edges(p, 5, 0, SliceGrid::Anchored);
  EXPECT_DOUBLE_EQ(o.left.px.x, 15.0);
  EXPECT_DOUBLE_EQ(o.left.px.y, 19.0);
}

TEST(LeadingEdges, FixedGridFollowsTheImageColumns) {
  cv::Mat lab = labels_with({{{13, 10, 60, 10}, 1}});
  const EdgePair e = leading_edges(bottom_profile(lab, {1}), 5, 2, SliceGrid::Fixed);
  // Slices [10,14] (holds 13,14), [15,19], [20,24] -> centre 22.
  EXPECT_DOUBLE_EQ(e.left.px.x, 22.0);
  EXPECT_EQ(e.left.slice, 4);
  // From the right: [70,74] (holds 70..72), [65,69], [60,64] -> centre 62.
  EXPECT_DOUBLE_EQ(e.right.px.x, 62.0);
}

TEST(LeadingEdges, GapsBetweenDaughtersAndForeignLabels) {
  // Two daughters (labels 1, 2) 13 px wide, and a foreign component (3) farther out.
  cv::Mat lab = labels_with({{{10, 20, 13, 10}, 1}, {{60, 20, 13, 12}, 2}, {{85, 5, 10, 50}, 3}});
  const EdgePair e = leading_edges(bottom_profile(lab, {1, 2}), 5, 2, SliceGrid::Anchored);
  // Left: [10,14], [15,19], [20,24] -> centre 22, on the left daughter (bottom row 29).
  EXPECT_DOUBLE_EQ(e.left.px.x, 22.0);
  EXPECT_DOUBLE_EQ(e.left.px.y, 29.0);
  // Right: [68,72], [63,67], [58,62] (holds 60..62) -> centre 60, bottom row 31.
  EXPECT_DOUBLE_EQ(e.right.px.x, 60.0);
  EXPECT_DOUBLE_EQ(e.right.px.y, 31.0);
  EXPECT_FALSE(e.narrow);
  // A daughter only two slices wide: the third droplet slice lies across the gap, in the other.
  cv::Mat lab2 = labels_with({{{10, 20, 8, 10}, 1}, {{60, 20, 18, 12}, 2}});
  const EdgePair f = leading_edges(bottom_profile(lab2, {1, 2}), 5, 2, SliceGrid::Anchored);
  EXPECT_DOUBLE_EQ(f.left.px.x, 62.0);
  EXPECT_DOUBLE_EQ(f.right.px.x, 65.0);
  // No droplet pixels: no edges.
  EXPECT_FALSE(leading_edges(bottom_profile(lab, {}), 5, 2, SliceGrid::Anchored).left.valid());
}

TEST(LeadingEdges, NarrowDropletUsesTheMiddleSlice) {
  cv::Mat lab = labels_with({{{40, 10, 12, 12}, 1}});  // 3 slices: too few for inset 2
  const EdgePair e = leading_edges(bottom_profile(lab, {1}), 5, 2, SliceGrid::Anchored);
  EXPECT_TRUE(e.narrow);
  ASSERT_TRUE(e.left.valid());
  EXPECT_DOUBLE_EQ(e.left.px.x, e.right.px.x);
  EXPECT_DOUBLE_EQ(e.left.px.x, 45.0);
  EXPECT_DOUBLE_EQ(e.left.px.y, 21.0);
}

TEST(SplittingAngle, GeometryOfFig6Inset) {
  const cv::Point2d o(100, 50);
  EXPECT_NEAR(splitting_angle_deg(o, {90, 60}, {110, 60}), 90.0, 1e-12);
  EXPECT_NEAR(splitting_angle_deg(o, {50, 50}, {150, 50}), 180.0, 1e-12);
  // 60° split: edges at ±tan(30°) of their depth.
  const double d = 40.0, x = d * std::tan(M_PI / 6);
  EXPECT_NEAR(splitting_angle_deg(o, {100 - x, 50 + d}, {100 + x, 50 + d}), 60.0, 1e-9);
  EXPECT_TRUE(std::isnan(splitting_angle_deg(o, o, {1, 1})));
  const cv::Point2d b = bottom_centre_origin({10, 20}, {30, 24});
  EXPECT_DOUBLE_EQ(b.x, 20.0);
  EXPECT_DOUBLE_EQ(b.y, 22.0);
  EXPECT_DOUBLE_EQ(mean_travel({10, 20}, {30, 24}, {5, 30}, {35, 38}), 12.0);
}

TEST(EdgeVelocity, StraightPathsGiveTheirSlopesAndAngle) {
  std::vector<FrameRecord> recs;
  for (long f = 0; f < 40; ++f) {
    FrameRecord r;
    r.frame = f;
    r.left = {{100.0 - 0.5 * f, 50.0 + 1.0 * f}, 1};
    r.right = {{200.0 + 0.5 * f, 50.0 + 1.0 * f}, 2};
    r.flag = f == 7 ? EdgeFlag::Jump : EdgeFlag::Ok;  // an untrusted frame is left out
    if (f == 7) r.left.px.x = 0.0;
    recs.push_back(r);
  }
  gd::Calibration cal;
  cal.mm_per_px = 0.4;
  cal.fps = 50.0;
  const Velocities v = edge_velocities(recs, 10, 39, cal, 5);
  ASSERT_TRUE(v.valid) << v.status;
  EXPECT_EQ(v.points, 30);
  EXPECT_NEAR(v.v_vert_mm_s, 1.0 * 0.4 * 50.0, 1e-9);
  EXPECT_NEAR(v.v_hor_mm_s, 0.5 * 0.4 * 50.0, 1e-9);
  EXPECT_NEAR(v.alpha_velocity_deg, 2.0 * std::atan(0.5) * 180.0 / M_PI, 1e-9);
  const Velocities all = edge_velocities(recs, 0, 39, cal, 5);
  EXPECT_EQ(all.points, 39);
  EXPECT_NEAR(all.v_vert_mm_s, 20.0, 1e-9);
  EXPECT_FALSE(edge_velocities(recs, 30, 32, cal, 5).valid);
  gd::Calibration no_fps;
  no_fps.mm_per_px = 0.4;
  EXPECT_FALSE(edge_velocities(recs, 0, 39, no_fps, 5).valid);
}

TEST(RepetitionAverage, CommonRangeMeanAndSpread) {
  AlphaSeries a{{0, 1, 2, 3, 4, 5}, {180, 170, 160, 150, 140, 130}};
  AlphaSeries b{{0.5, 1.5, 2.5, 3.5}, {176, 166, 156, 146}};
  AlphaSeries c{{0.2, 1.2, 2.2, 3.2, 4.2}, {178, 168, 158, 148, 138}};
  const AlphaCurve m = average_on_grid({a, b, c}, 1.0);
  // Common range: 0.5 .. 3.5 -> bins [0,1), [1,2), [2,3), [3,4).
  ASSERT_EQ(m.y_mm.size(), 4u);
  EXPECT_DOUBLE_EQ(m.y_mm[0], 0.5);
  EXPECT_DOUBLE_EQ(m.y_mm[3], 3.5);
  EXPECT_NEAR(m.mean_deg[1], (170.0 + 166.0 + 168.0) / 3.0, 1e-12);
  EXPECT_NEAR(m.std_deg[1], 2.0, 1e-12);
  EXPECT_EQ(m.repetitions[2], 3);
  EXPECT_TRUE(average_on_grid({a, AlphaSeries{{10, 11}, {1, 2}}}, 1.0).y_mm.empty());
  EXPECT_THROW(average_on_grid({a}, 0.0), gd::Error);
}

TEST(Settings, ThresholdsAndPixels) {
  EXPECT_TRUE(Threshold::parse("otsu", "--x").otsu);
  const Threshold t = Threshold::parse("120.5", "--x");
  EXPECT_FALSE(t.otsu);
  EXPECT_DOUBLE_EQ(t.value, 120.5);
  EXPECT_EQ(t.describe(), "fixed 120.5");
  EXPECT_THROW(Threshold::parse("12x", "--white-threshold"), gd::Error);
  TrackerSettings s;
  const PixelSettings p = pixels(s, 0.39);
  EXPECT_NEAR(p.bulk_px, 1.7 / 0.39, 1e-12);
  EXPECT_EQ(p.window_px, 13);  // 3 × 4.36 px, odd
  EXPECT_EQ(p.morphology_px % 2, 1);
  EXPECT_NEAR(p.min_area_px, 25.0 / (0.39 * 0.39), 1e-9);
  EXPECT_THROW(pixels(s, 0.0), gd::Error);
  s.segmentation.fraction = Threshold::parse("1.5", "--fraction-threshold");
  EXPECT_THROW(s.validate(), gd::Error);
  TrackerSettings ok;
  EXPECT_NO_THROW(ok.validate());
  EXPECT_EQ(ok.to_json()["segmentation"]["white_threshold"], "otsu");
  EXPECT_THROW(lighting_from_string("side"), gd::Error);
  EXPECT_EQ(origin_from_string("centre"), OriginMode::Centre);
}

}  // namespace
