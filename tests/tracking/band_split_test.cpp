// Bands and splits at the resolution of one droplet-particle diameter (tracking/
// droplet_bodies.hpp): the band's thickness on drawn shapes and on synthetic footage whose band
// thins linearly (tests/tracking/band_clip.hpp), the split time against the true detachment,
// and first frames that hold several droplets.
#include <cmath>
#include <fstream>
#include <iostream>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "tests/support/test_support.hpp"
#include "tests/tracking/band_clip.hpp"
#include "tracking/droplet_bodies.hpp"
#include "tracking/segmentation.hpp"
#include "tracking/track_reader.hpp"
#include "tracking/track_report.hpp"
#include "tracking/tracker.hpp"

namespace {

using namespace gd::tracking;
using gd::testing::BandClip;
using gd::testing::BandClipParams;
namespace fs = std::filesystem;

// Two discs of radius r joined by a horizontal band `t` px thick; white = the shape.
cv::Mat two_lobes(int r, int t, int gap) {
  cv::Mat m(4 * r, 4 * r + gap + 20, CV_8U, cv::Scalar(0));
  const cv::Point a(10 + r, 2 * r), b(10 + 3 * r + gap, 2 * r);
  cv::circle(m, a, r, 255, cv::FILLED);
  cv::circle(m, b, r, 255, cv::FILLED);
  if (t > 0) m(cv::Rect(a.x, a.y - t / 2, b.x - a.x, t)).setTo(255);
  return m;
}

std::vector<int> all_lobes(const Bodies& b) {
  std::vector<int> l;
  for (std::size_t i = 0; i < b.lobes.size(); ++i)
    if (b.lobes[i].body > 0) l.push_back(static_cast<int>(i));
  return l;
}

TEST(DropletBodies, BandWidthOfDrawnShapes) {
  for (int r : {25, 40})
    for (int gap : {6, 15})
      for (int t = 0; t <= 30; t += 3) {
        const cv::Mat m = two_lobes(r, t, gap);
        // The coarse view: one component, as a closing would give it.
        const Components coarse = find_components(m | two_lobes(r, 2 * r, gap), 1.0, {});
        BodyParams p;
        p.droplet_px = 3.0;
        const Bodies b = find_bodies(m, coarse, p, {});
        const auto lobes = all_lobes(b);
        ASSERT_EQ(lobes.size(), 2u) << "r " << r << " t " << t;
        const double w = band_width_px(b, lobes);
        // Closing with a 3 px disc widens a band by nothing, joins nothing across `gap`.
        EXPECT_NEAR(w, t, 1.0) << "r " << r << " gap " << gap << " t " << t;
        EXPECT_EQ(b.components.list.size(), t >= 3 ? 1u : 2u) << "r " << r << " t " << t;
      }
}

TEST(DropletBodies, SeparateComponentsJoinedByABandAreOneBody) {
  const cv::Mat m = two_lobes(30, 6, 12);
  // The coarse view lost the band (as an opening does): two components.
  const Components coarse = find_components(two_lobes(30, 0, 12), 1.0, {});
  ASSERT_EQ(coarse.list.size(), 2u);
  BodyParams p;
  p.droplet_px = 3.0;
  const Bodies b = find_bodies(m, coarse, p, {});
  EXPECT_EQ(b.components.list.size(), 1u);
  EXPECT_NEAR(b.components.list[0].area_px, coarse.list[0].area_px + coarse.list[1].area_px, 1);
  EXPECT_TRUE(std::isnan(band_width_px(b, {all_lobes(b).front()})));
}

gd::Calibration calibration(const BandClipParams& p) {
  gd::Calibration c;
  c.mm_per_px = p.mm_per_px;
  c.fps = p.fps;
  return c;
}

RepetitionResult track(const std::shared_ptr<const BandClip>& clip, const TrackerSettings& s) {
  const Tracker tracker(s, calibration(clip->params()));
  auto src = gd::testing::band_source(clip);
  TrackOptions opt;
  opt.quiet = true;
  return tracker.track(*src, {}, opt);
}

struct Case {
  double band_mm;
  int zero_frame;
  double lobe_mm, gap_mm, mm_per_px, apart;
  std::uint64_t seed;
  BandClipParams params(int frames_after_zero) const {
    BandClipParams p;
    p.band_start_mm = band_mm;
    p.band_zero_frame = zero_frame;
    p.lobe_radius_mm = lobe_mm;
    p.gap_mm = gap_mm;
    p.mm_per_px = mm_per_px;
    p.apart_mm_per_frame = apart;
    p.seed = seed;
    p.frames = zero_frame + frames_after_zero;
    return p;
  }
};

TEST(BandSplit, LinearlyThinningBandSplitsAtDetachmentAndIsMeasured) {
  TrackerSettings s;
  s.fit.min_points = 4;
  // Band widths 6–13 mm, thinning over 30–70 frames, lobes 8–12 mm, scales 0.30–0.45 mm/px
  // (d = 2.4–3.7 px), lobes still or moving apart. (The cover level of droplet_bodies.cpp was
  // chosen on the bench's seeds 11–15, bench/RESULTS.md; these seeds were not looked at before.)
  const std::vector<Case> cases = {
      {10.0, 35, 10.0, 5.0, 0.39, 0.0, 31},  {7.0, 55, 9.0, 3.0, 0.36, 0.0, 32},
      {13.0, 50, 12.0, 7.0, 0.30, 0.04, 33}, {6.0, 30, 8.0, 4.0, 0.45, 0.0, 34},
      {12.0, 70, 11.0, 2.5, 0.42, 0.02, 35},
  };
  for (const Case& c : cases) {
    const BandClipParams p = c.params(8);
    auto clip = std::make_shared<BandClip>(p);
    const RepetitionResult r = track(clip, s);
    const double d = clip->droplet_px();
    const int truth = clip->detachment_frame();
    ASSERT_EQ(r.records.size(), static_cast<std::size_t>(p.frames));
    ASSERT_FALSE(r.splits.empty()) << "seed " << c.seed;
    const long split = r.splits.front().frame;
    double worst = 0.0;
    for (const auto& rec : r.records) {
      const double t = clip->band_px(static_cast<int>(rec.frame));
      if (t <= d) continue;
      EXPECT_TRUE(std::isfinite(rec.band_px)) << "seed " << c.seed << " frame " << rec.frame;
      worst = std::max(worst, std::abs(rec.band_px - t) / d);
      EXPECT_NEAR(rec.band_px, t, d) << "seed " << c.seed << " frame " << rec.frame;
    }
    std::cout << "seed " << c.seed << ": split at frame " << split << ", detachment " << truth
              << "; band error at most " << worst << " d\n";
    EXPECT_NEAR(static_cast<double>(split), truth, 2.0) << "seed " << c.seed;
    EXPECT_EQ(r.splits.front().children.size(), 2u);
    int joined = 0, before = 0;
    for (const auto& rec : r.records)
      if (rec.frame < split) {
        ++before;
        joined += rec.n_fragments == 1;
      }
    EXPECT_EQ(joined, before) << "seed " << c.seed << ": pieces before the split";
  }
}

TEST(BandSplit, FirstFrameWithTwoDropletsIsNotReducedToOne) {
  for (std::uint64_t seed : {21u, 22u}) {
    BandClipParams p;
    p.second_droplet_mm = 6.0 + static_cast<double>(seed % 2);
    p.band_start_mm = 9.0;
    p.frames = 12;
    p.seed = seed;
    auto clip = std::make_shared<BandClip>(p);
    TrackerSettings s;
    s.fit.min_points = 4;
    try {
      track(clip, s);
      ADD_FAILURE() << "two droplets tracked as one";
    } catch (const gd::Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("2 droplets"), std::string::npos) << m;
      EXPECT_NE(m.find("frame 0"), std::string::npos) << m;
      EXPECT_NE(m.find("--droplet"), std::string::npos) << m;
    }
    // Picked: the second from the left is the small disc, the first the two-lobe droplet.
    s.first_droplet = 2;
    const RepetitionResult right = track(clip, s);
    s.first_droplet = 1;
    const RepetitionResult left = track(clip, s);
    EXPECT_LT(right.initial_area_px, 0.5 * left.initial_area_px);
    EXPECT_GT(right.centroid0_px.x, left.centroid0_px.x);
    EXPECT_TRUE(std::isnan(right.records.front().band_px));
    EXPECT_TRUE(std::isfinite(left.records.front().band_px));
  }
}

TEST(BandSplit, TrackCliNamesTheDropletsAndPicksOne) {
  gd::test::TempDir tmp;
  BandClipParams p;
  p.second_droplet_mm = 6.0;
  p.band_start_mm = 9.0;
  p.frames = 8;
  p.seed = 23;
  const BandClip clip(p);
  const std::string video = (tmp / "two.avi").string();
  {
    gd::FrameSinkOptions o;
    o.fps = p.fps;
    auto sink = gd::create_frame_sink(video, o);
    for (int f = 0; f < p.frames; ++f) sink->write(clip.render(f));
    sink->commit();
  }
  const std::string track =
      gd::test::tool("track").string() + " -q " + video + " --scale 0.39 --fit-min-points 4 -o ";
  const auto bad = gd::test::run_command(track + (tmp / "a").string());
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_NE(bad.err.find("2 droplets in the first frame"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("--droplet 1..2"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(tmp / "a"));
  const auto usage = gd::test::run_command(track + (tmp / "b").string() + " --droplet 0");
  EXPECT_EQ(usage.exit_code, 2) << usage.err;
  // Exit 3: tracked and written, but a clip of 8 frames has no alpha(y_h) to fit.
  const auto ok = gd::test::run_command(track + (tmp / "c").string() + " --droplet largest");
  EXPECT_TRUE(ok.exit_code == 0 || ok.exit_code == 3) << ok.err;
  const TrackOutput out = read_track_output(tmp / "c");
  ASSERT_EQ(out.repetitions.size(), 1u);
  EXPECT_TRUE(std::isfinite(out.repetitions[0].band_mm.front()));  // the two-lobe one
}

// Writes the bench's clips (bench/RESULTS.md, "Tracker", split time before/after): run with
// GD_BAND_CLIPS=DIR test_tracking --gtest_also_run_disabled_tests
// --gtest_filter=BandSplitBench.*. Each case is DIR/caseN.avi (lossless) and DIR/caseN.txt
// (scale, fps, true detachment frame and droplet-particle diameter in px).
TEST(BandSplitBench, DISABLED_WriteClips) {
  const char* dir = std::getenv("GD_BAND_CLIPS");
  ASSERT_NE(dir, nullptr) << "set GD_BAND_CLIPS";
  const std::vector<Case> cases = {
      {11.0, 40, 10.0, 6.0, 0.39, 0.0, 11},  {8.0, 60, 9.0, 3.0, 0.39, 0.0, 12},
      {14.0, 45, 12.0, 8.0, 0.30, 0.05, 13}, {6.0, 30, 8.0, 4.0, 0.45, 0.0, 14},
      {11.0, 70, 10.0, 2.0, 0.39, 0.02, 15}, {11.0, 120, 10.0, 6.0, 0.39, 0.0, 16},
      {11.0, 160, 12.0, 4.0, 0.39, 0.0, 17}, {11.0, 250, 10.0, 6.0, 0.39, 0.0, 18},
  };
  int k = 0;
  for (const Case& c : cases) {
    BandClipParams p = c.params(10);
    p.sink_mm_per_frame = std::min(0.3, 15.0 / c.zero_frame);
    const BandClip clip(p);
    const std::string base = std::string(dir) + "/case" + std::to_string(++k);
    gd::FrameSinkOptions o;
    o.fps = p.fps;
    auto sink = gd::create_frame_sink(base + ".avi", o);
    for (int f = 0; f < p.frames; ++f) sink->write(clip.render(f));
    sink->commit();
    std::ofstream t(base + ".txt");
    t << "mm_per_px " << p.mm_per_px << "\nfps " << p.fps << "\ndetachment_frame "
      << clip.detachment_frame() << "\ndroplet_px " << clip.droplet_px() << "\nseed " << c.seed
      << "\n";
  }
}

}  // namespace
