// Fragments from frame to frame: continuity by overlap, splits once the pieces stay apart,
// merges, and components that never belonged to the droplet. Also the segmenter's ROI.
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/components.hpp"
#include "tracking/fragment_tracker.hpp"
#include "tracking/segmentation.hpp"

namespace {

using namespace gd::tracking;

// Components of a mask drawn with filled rectangles.
Components comps(const std::vector<cv::Rect>& rects) {
  cv::Mat m(80, 120, CV_8U, cv::Scalar(0));
  for (const auto& r : rects) m(r).setTo(255);
  return find_components(m, 10.0, border_zone(m.size(), {}));
}

TEST(Components, AreaFilterAndBorder) {
  const Components c = comps({{10, 10, 20, 20}, {50, 50, 2, 2}, {0, 50, 10, 10}});
  ASSERT_EQ(c.list.size(), 2u);  // the 4-px speck is dropped
  EXPECT_FALSE(c.list[0].touches_border);
  EXPECT_TRUE(c.list[1].touches_border);
  EXPECT_DOUBLE_EQ(c.largest()->area_px, 400.0);
  cv::Mat roi(80, 120, CV_8U, cv::Scalar(255));
  roi(cv::Rect(0, 0, 31, 80)).setTo(0);  // the ROI starts at x = 31
  cv::Mat m(80, 120, CV_8U, cv::Scalar(0));
  m(cv::Rect(31, 10, 20, 20)).setTo(255);
  EXPECT_TRUE(find_components(m, 10.0, border_zone(m.size(), roi)).list[0].touches_border);
}

TEST(FragmentTracker, SplitCountsOnceThePiecesStayApart) {
  FragmentTracker t(3, 0);
  t.start(comps({{20, 20, 60, 20}}), 1, 0, 0.0);
  EXPECT_EQ(t.update(comps({{21, 20, 60, 20}}), 1, 0.02).size(), 1u);
  // Apart from frame 2 on.
  for (long f = 2; f < 6; ++f)
    EXPECT_EQ(t.update(comps({{18, 22, 25, 20}, {57, 22, 25, 20}}), f, f * 0.02).size(), 2u);
  ASSERT_EQ(t.splits().size(), 1u);
  EXPECT_EQ(t.splits()[0].frame, 2);
  EXPECT_DOUBLE_EQ(t.splits()[0].time_s, 0.04);
  EXPECT_EQ(t.splits()[0].parent, 0);
  EXPECT_EQ(t.splits()[0].children, (std::vector<int>{1, 2}));  // left to right
  const auto fr = t.fragments();
  ASSERT_EQ(fr.size(), 3u);
  EXPECT_EQ(fr[0].last_frame, 1);
  EXPECT_EQ(fr[1].generation, 1);
  EXPECT_EQ(fr[2].first_frame, 2);
}

TEST(FragmentTracker, AFlickeringBandIsNoSplit) {
  FragmentTracker t(3, 0);
  t.start(comps({{20, 20, 60, 20}}), 1, 0, 0.0);
  t.update(comps({{20, 20, 25, 20}, {55, 20, 25, 20}}), 1, 0.02);  // apart for 2 frames
  t.update(comps({{20, 20, 25, 20}, {55, 20, 25, 20}}), 2, 0.04);
  t.update(comps({{20, 20, 60, 20}}), 3, 0.06);  // joined again
  EXPECT_TRUE(t.splits().empty());
  EXPECT_EQ(t.fragments().size(), 1u);
}

TEST(FragmentTracker, ForeignComponentsAreNotDroplet) {
  FragmentTracker t(2, 0);
  // A droplet and, at frame 0 already, a tracer cluster elsewhere; later a new blob appears.
  const Components first = comps({{20, 20, 30, 20}, {90, 5, 10, 10}});
  t.start(first, 1, 0, 0.0);
  const auto l = t.update(comps({{21, 21, 30, 20}, {90, 5, 10, 10}, {80, 60, 15, 15}}), 1, 0.02);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0], 1);
}

TEST(FragmentTracker, MergedFragmentsAreRecorded) {
  FragmentTracker t(1, 0);
  t.start(comps({{10, 20, 100, 20}}), 1, 0, 0.0);
  t.update(comps({{10, 20, 30, 20}, {80, 20, 30, 20}}), 1, 0.02);  // split (persist 1)
  ASSERT_EQ(t.splits().size(), 1u);
  const auto l = t.update(comps({{10, 20, 100, 20}}), 2, 0.04);  // they touch again
  EXPECT_EQ(l.size(), 1u);
  int merged = 0;
  for (const auto& f : t.fragments()) merged += f.merged_into >= 0;
  EXPECT_EQ(merged, 1);
}

// A sparse band hides its last chain for longer than the persistence and shows it again: the
// daughters join again soon after the split, which is then undone, and the later parting is
// the first split, not a second generation.
TEST(FragmentTracker, DaughtersJoiningAgainSoonUndoTheSplit) {
  for (const int rejoin : {0, 4}) {
    FragmentTracker t(2, rejoin);
    t.start(comps({{10, 20, 100, 20}}), 1, 0, 0.0);
    long f = 1;
    for (; f <= 3; ++f) t.update(comps({{10, 20, 40, 20}, {70, 20, 40, 20}}), f, 0.02 * f);
    ASSERT_EQ(t.splits().size(), 1u);  // apart from frame 1, counted at frame 2
    for (; f <= 5; ++f) t.update(comps({{10, 20, 100, 20}}), f, 0.02 * f);  // joined at 4
    for (; f <= 9; ++f) t.update(comps({{10, 20, 40, 20}, {70, 20, 40, 20}}), f, 0.02 * f);
    const auto& s = t.splits();
    if (rejoin == 0) {  // as before: the survivor's parting is a second-generation split
      ASSERT_EQ(s.size(), 2u);
      EXPECT_EQ(s[1].generation, 2);
      continue;
    }
    ASSERT_EQ(s.size(), 1u) << "rejoin " << rejoin;
    EXPECT_EQ(s[0].frame, 6);
    EXPECT_EQ(s[0].generation, 1);
    EXPECT_EQ(s[0].parent, 0);
    // The undone daughters are gone; the parent lived on to frame 5.
    const auto fr = t.fragments();
    ASSERT_EQ(fr.size(), 3u);
    EXPECT_EQ(fr[0].last_frame, 5);
    EXPECT_EQ(fr[1].first_frame, 6);
  }
}

TEST(FragmentTracker, DaughtersJoiningAfterTheWindowStaySplit) {
  FragmentTracker t(1, 2);
  t.start(comps({{10, 20, 100, 20}}), 1, 0, 0.0);
  long f = 1;
  for (; f <= 4; ++f) t.update(comps({{10, 20, 40, 20}, {70, 20, 40, 20}}), f, 0.02 * f);
  t.update(comps({{10, 20, 100, 20}}), f, 0.02 * f);  // 4 frames after the split: a merge
  ASSERT_EQ(t.splits().size(), 1u);
  int merged = 0;
  for (const auto& fr : t.fragments()) merged += fr.merged_into >= 0;
  EXPECT_EQ(merged, 1);
}

TEST(Segmentation, RoiAndBackground) {
  // A white block (the droplet) and a bright strip that the ROI mask excludes.
  cv::Mat frame(120, 160, CV_8U, cv::Scalar(20));
  frame(cv::Rect(50, 40, 50, 40)).setTo(220);
  frame(cv::Rect(0, 100, 160, 20)).setTo(230);
  cv::Mat roi(frame.size(), CV_8U, cv::Scalar(255));
  roi(cv::Rect(0, 95, 160, 25)).setTo(0);
  TrackerSettings s;
  DropletSegmenter seg(s, 0.39, roi);
  const Segmentation out = seg.segment(frame);
  ASSERT_EQ(out.components.list.size(), 1u);
  const auto& c = out.components.list[0];
  EXPECT_NEAR(c.area_px, 2000.0, 200.0);
  EXPECT_FALSE(c.touches_border);
  EXPECT_GE(seg.white_threshold(), 20.0);
  EXPECT_LT(seg.white_threshold(), 220.0);
  // A background frame with the strip removes it without a mask.
  cv::Mat bg(frame.size(), CV_8U, cv::Scalar(20));
  bg(cv::Rect(0, 100, 160, 20)).setTo(230);
  DropletSegmenter seg2(s, 0.39, {}, bg);
  const Segmentation out2 = seg2.segment(frame);
  ASSERT_EQ(out2.components.list.size(), 1u);
  EXPECT_NEAR(out2.components.list[0].area_px, 2000.0, 200.0);
  // Without either, the strip touches the border.
  DropletSegmenter seg3(s, 0.39);
  const Segmentation out3 = seg3.segment(frame);
  bool border = false;
  for (const auto& k : out3.components.list) border = border || k.touches_border;
  EXPECT_TRUE(border);
  // A mask of another size is an error naming it.
  DropletSegmenter bad(s, 0.39, cv::Mat(10, 10, CV_8U, cv::Scalar(255)));
  EXPECT_THROW(bad.segment(frame), gd::Error);
}

}  // namespace
