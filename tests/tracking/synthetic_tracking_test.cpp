// The tracker on synthetic droplet footage with a known answer (tests/tracking/
// synthetic_droplet.hpp): leading edges, the α(y_h) fit, the split time and the split tree,
// the edge velocities, and a droplet that sinks straight without splitting.
#include <cmath>
#include <iostream>

#include <opencv2/core.hpp>

#include "data_samples/synthetic_droplet.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/track_report.hpp"
#include "tracking/tracker.hpp"

namespace {

using gd::samples::DropletClipParams;
using gd::samples::SyntheticDropletClip;
using namespace gd::tracking;

gd::Calibration calibration(const DropletClipParams& p) {
  gd::Calibration c;
  c.mm_per_px = p.mm_per_px;
  c.fps = p.fps;
  return c;
}

TrackReport track(const std::shared_ptr<const SyntheticDropletClip>& clip,
                  const TrackerSettings& s = {}) {
  const gd::Calibration cal = calibration(clip->params());
  const Tracker tracker(s, cal);
  auto src = gd::samples::droplet_source(clip);
  TrackOptions opt;
  opt.quiet = true;
  std::vector<RepetitionResult> repetitions;
  repetitions.push_back(tracker.track(*src, {}, opt));
  return make_report(std::move(repetitions), s, cal);
}

// Straight-line slope of v(t), to compute the known velocities over the tracker's window.
double slope(const std::vector<double>& t, const std::vector<double>& v) {
  double mt = 0, mv = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    mt += t[i];
    mv += v[i];
  }
  mt /= static_cast<double>(t.size());
  mv /= static_cast<double>(t.size());
  double a = 0, b = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    a += (t[i] - mt) * (v[i] - mv);
    b += (t[i] - mt) * (t[i] - mt);
  }
  return a / b;
}

TEST(SyntheticTracking, SplittingDropletRecoversEdgesAngleAndSplitTime) {
  DropletClipParams p;  // α_asym 60°, k2 0.08 /mm, split at frame 44, 160 frames
  auto clip = std::make_shared<SyntheticDropletClip>(p);
  const TrackerSettings s;
  const TrackReport rep = track(clip, s);
  const RepetitionResult& r = rep.repetitions.front();
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(p.frames));
  ASSERT_TRUE(r.stop_reason.empty()) << r.stop_reason;

  // Leading edges against the known trajectory points, every usable frame.
  const double w = s.edges.slice_px;
  double worst = 0.0, sum = 0.0;
  int n = 0, usable = 0;
  for (const auto& rec : r.records) {
    if (!rec.usable()) continue;
    ++usable;
    const int f = static_cast<int>(rec.frame);
    for (const auto& [got, want] : {std::pair{rec.left.px, clip->left_edge_px(f)},
                                    std::pair{rec.right.px, clip->right_edge_px(f)}}) {
      const double e = cv::norm(got - want);
      worst = std::max(worst, e);
      sum += e;
      ++n;
      EXPECT_LE(e, w) << "frame " << f << ": edge at " << got << ", truth " << want;
    }
  }
  std::cout << "leading-edge error: mean " << sum / n << " px, max " << worst << " px over " << n
            << " edges (slice width " << w << " px)\n";
  EXPECT_GE(usable, p.frames - 2);

  // α starts at 180° with the bottom-centre origin and follows the law.
  EXPECT_NEAR(r.records.front().alpha_deg, 180.0, 1e-9);
  // One binary split, at the frame the band disappears, into two first-generation daughters.
  ASSERT_EQ(r.splits.size(), 1u);
  EXPECT_NEAR(static_cast<double>(r.splits[0].frame), p.split_frame, 2.0);
  EXPECT_NEAR(r.splits[0].time_s, p.split_frame / p.fps, 2.0 / p.fps);
  EXPECT_EQ(r.splits[0].parent, 0);
  EXPECT_EQ(r.splits[0].generation, 1);
  EXPECT_EQ(r.splits[0].children.size(), 2u);
  for (const auto& rec : r.records)
    EXPECT_EQ(rec.n_fragments, rec.frame < r.splits[0].frame ? 1 : 2) << "frame " << rec.frame;

  // The fit.
  const FitResult& fit = rep.fit;
  ASSERT_TRUE(fit.converged) << fit.status;
  std::cout << "fit: alpha_asym " << fit.alpha_asym_deg << " +- " << fit.alpha_asym_se
            << " deg (truth " << p.alpha_asym_deg << "), k1 " << fit.k1_deg << " (truth "
            << clip->k1_deg() << "), k2 " << fit.k2_per_mm << " /mm (truth " << p.k2_per_mm
            << "), R^2 " << fit.r2 << "\n";
  EXPECT_NEAR(fit.alpha_asym_deg, p.alpha_asym_deg, 1.0);
  EXPECT_NEAR(fit.k2_per_mm, p.k2_per_mm, 0.1 * p.k2_per_mm);
  EXPECT_NEAR(fit.k1_deg, clip->k1_deg(), 5.0);
  EXPECT_GT(fit.r2, 0.99);
  EXPECT_GT(fit.alpha_asym_se, 0.0);
  EXPECT_LT(fit.alpha_asym_se, 1.0);
  EXPECT_NEAR(fit.y_min_mm, 0.0, 1.0);
  EXPECT_NEAR(fit.y_max_mm, clip->y_h_mm(p.frames - 1), 2.0);

  // Velocities over the post-detachment window, against the known edge paths over it.
  const Velocities& v = r.velocities;
  ASSERT_TRUE(v.valid) << v.status;
  EXPECT_EQ(v.first_frame, r.splits[0].frame);
  std::vector<double> t, lx, ly, rx;
  for (long f = v.first_frame; f <= v.last_frame; ++f) {
    t.push_back(static_cast<double>(f));
    lx.push_back(clip->left_edge_px(static_cast<int>(f)).x);
    ly.push_back(clip->left_edge_px(static_cast<int>(f)).y);
    rx.push_back(clip->right_edge_px(static_cast<int>(f)).x);
  }
  const double k = p.mm_per_px * p.fps;
  const double vv = slope(t, ly) * k, vh = 0.5 * (slope(t, rx) - slope(t, lx)) * k;
  const double av = 2.0 * std::atan(vh / vv) * 180.0 / M_PI;
  std::cout << "velocities: v_vert " << v.v_vert_mm_s << " (truth " << vv << ") v_hor "
            << v.v_hor_mm_s << " (truth " << vh << ") mm/s, alpha from velocities "
            << v.alpha_velocity_deg << " (truth " << av << ") deg\n";
  EXPECT_NEAR(v.v_vert_mm_s, vv, 0.02 * vv);
  EXPECT_NEAR(v.v_hor_mm_s, vh, 0.03 * vh);
  EXPECT_NEAR(v.alpha_velocity_deg, av, 1.0);
}

TEST(SyntheticTracking, DropletSinkingStraightReportsNoSplit) {
  DropletClipParams p;
  p.mode = DropletClipParams::Mode::Straight;  // D = 10 mm (Metzger et al., S4)
  p.frames = 80;
  auto clip = std::make_shared<SyntheticDropletClip>(p);
  const TrackReport rep = track(clip);
  const RepetitionResult& r = rep.repetitions.front();
  EXPECT_TRUE(r.splits.empty());
  EXPECT_TRUE(rep.no_split);
  EXPECT_FALSE(rep.fit.converged);
  EXPECT_TRUE(std::isnan(rep.fit.alpha_asym_deg));
  EXPECT_NE(rep.fit.status.find("no split"), std::string::npos) << rep.fit.status;
  int usable = 0;
  for (const auto& rec : r.records) {
    EXPECT_EQ(rec.n_fragments, 1) << "frame " << rec.frame;
    usable += rec.usable();
  }
  EXPECT_EQ(usable, p.frames);
  // It sinks at the known rate, vertically.
  ASSERT_TRUE(r.velocities.valid) << r.velocities.status;
  EXPECT_NEAR(r.velocities.v_vert_mm_s, p.y_h_mm_per_frame * p.fps,
              0.03 * p.y_h_mm_per_frame * p.fps);
  EXPECT_NEAR(r.velocities.v_hor_mm_s, 0.0, 0.5);
  EXPECT_TRUE(std::isnan(r.velocities.alpha_velocity_deg));
}

TEST(SyntheticTracking, SecondSplitsFormTheNextGenerationAndEndTheFit) {
  DropletClipParams p;
  p.frames = 110;
  p.second_split_start = 80;
  p.second_split_frame = 95;
  auto clip = std::make_shared<SyntheticDropletClip>(p);
  const TrackReport rep = track(clip);
  const RepetitionResult& r = rep.repetitions.front();
  ASSERT_EQ(r.splits.size(), 3u) << "one first split, then each daughter splits";
  EXPECT_EQ(r.splits[0].generation, 1);
  std::vector<int> daughters = r.splits[0].children;
  std::sort(daughters.begin(), daughters.end());
  std::vector<int> parents;
  for (std::size_t i = 1; i < r.splits.size(); ++i) {
    EXPECT_EQ(r.splits[i].generation, 2);
    EXPECT_EQ(r.splits[i].children.size(), 2u);
    EXPECT_GT(r.splits[i].frame, p.second_split_start);
    EXPECT_LE(r.splits[i].frame, p.second_split_frame + 2);
    parents.push_back(r.splits[i].parent);
  }
  std::sort(parents.begin(), parents.end());
  EXPECT_EQ(parents, daughters);
  // The first split's α(y_h) ends before the second generation appears.
  long first_gen2 = r.splits[1].frame;
  for (const auto& e : r.splits)
    first_gen2 = std::min(first_gen2, e.generation == 2 ? e.frame : first_gen2);
  EXPECT_EQ(r.fit_last_frame, first_gen2 - 1);
  EXPECT_EQ(r.records.back().n_fragments, 4);
  // Seven fragments in the tree: the droplet, two daughters, four granddaughters.
  EXPECT_EQ(r.fragments.size(), 7u);
}

TEST(SyntheticTracking, ReachingTheBorderEndsTheRunThere) {
  DropletClipParams p;
  p.mode = DropletClipParams::Mode::Straight;
  p.frames = 70;
  p.y_h_mm_per_frame = 2.0;  // reaches the bottom of the view after ~50 frames
  auto clip = std::make_shared<SyntheticDropletClip>(p);
  const TrackReport rep = track(clip);
  const RepetitionResult& r = rep.repetitions.front();
  EXPECT_LT(r.records.size(), static_cast<std::size_t>(p.frames));
  EXPECT_GT(r.records.size(), 40u);
  EXPECT_NE(r.stop_reason.find("border"), std::string::npos) << r.stop_reason;
  EXPECT_EQ(r.records.back().flag, EdgeFlag::Border);
  EXPECT_FALSE(r.records.back().usable());
}

TEST(SyntheticTracking, SixteenBitFootageTracksLikeEightBit) {
  DropletClipParams p;
  p.frames = 56;  // past the split at 44
  auto clip = std::make_shared<SyntheticDropletClip>(p);
  const TrackReport a = track(clip);
  // The same frames scaled to 16 bit, as a camera with a deeper sensor would give them.
  class Deep : public gd::FrameSource {
   public:
    explicit Deep(std::shared_ptr<const SyntheticDropletClip> c)
        : FrameSource("deep", 50.0), c_(std::move(c)) {}
    std::optional<gd::Frame> next() override {
      if (i_ >= c_->params().frames) return std::nullopt;
      return at(i_++);
    }
    gd::Frame at(long i) override {
      cv::Mat m;
      c_->render(static_cast<int>(i)).convertTo(m, CV_16U, 257.0);
      return make_frame(m, i, name_);
    }
    long size() const override { return c_->params().frames; }
    bool random_access() const override { return true; }

   private:
    std::shared_ptr<const SyntheticDropletClip> c_;
    long i_ = 0;
  };
  const gd::Calibration cal = calibration(p);
  const TrackerSettings s;
  Deep src(clip);
  TrackOptions opt;
  opt.quiet = true;
  const RepetitionResult b = Tracker(s, cal).track(src, {}, opt);
  ASSERT_EQ(b.records.size(), a.repetitions[0].records.size());
  ASSERT_EQ(b.splits.size(), 1u);
  EXPECT_EQ(b.splits[0].frame, a.repetitions[0].splits[0].frame);
  for (std::size_t i = 0; i < b.records.size(); ++i) {
    EXPECT_NEAR(b.records[i].left.px.x, a.repetitions[0].records[i].left.px.x, 5.0) << i;
    EXPECT_NEAR(b.records[i].right.px.y, a.repetitions[0].records[i].right.px.y, 3.0) << i;
  }
  EXPECT_NEAR(b.white_threshold / 257.0, a.repetitions[0].white_threshold, 2.0);
}

}  // namespace
