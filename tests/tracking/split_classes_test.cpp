// The split call on classes of clips, not points (the trust issue, item 3): droplet-area
// coverage, band-thinning speed, noise, blur, bulk beads in the band, an illumination gradient
// and H.264, each scored against the clip's own truth (tests/tracking/band_clip.hpp): the split
// frame against the true detachment, false splits (a daughter that "splits" again, or a droplet
// whose band never thins), and the velocity angle against the lobes' own.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/frame_sink_factory.hpp"
#include "core/frame_source.hpp"
#include "tests/support/test_support.hpp"
#include "tests/tracking/band_clip.hpp"
#include "tracking/tracker.hpp"

namespace {

using namespace gd::tracking;
using gd::testing::BandClip;
using gd::testing::BandClipParams;

struct SplitClass {
  std::string name;
  double coverage = 1.0;
  int thinning_frames = 40;  // the band goes from 11 mm to nothing over this many frames
  double noise = 6.0, blur = 0.0, band_bulk = 0.0, gradient = 0.0, mm_per_px = 0.39;
  double occluders = 0.0;  // share of bulk beads in front of the droplet
  double gap_mm = 4.0;     // between the lobes' outlines at the start
  bool h264 = false;
  bool splits = true;  // false: the band stays 5 mm thick
};

struct Score {
  long split_error = 0;  // split frame minus true detachment; only where both exist
  bool called = false;   // a first split was called
  int false_splits = 0;  // generation >= 2, or any split of a droplet that never detaches
  double angle_error = std::nan("");  // velocity angle minus the lobes' own [deg]
};

BandClipParams clip_params(const SplitClass& c, std::uint64_t seed) {
  BandClipParams p;
  p.seed = seed;
  p.coverage = c.coverage;
  p.noise_sigma = c.noise;
  p.blur_px = c.blur;
  p.band_bulk_fraction = c.band_bulk;
  p.gradient = c.gradient;
  p.mm_per_px = c.mm_per_px;
  p.occluder_fraction = c.occluders;
  p.size = cv::Size(static_cast<int>(156.0 / c.mm_per_px), static_cast<int>(101.0 / c.mm_per_px));
  p.band_start_mm = c.splits ? 11.0 : 5.0;
  p.band_zero_frame = c.splits ? c.thinning_frames : 1000000;
  // The lobes sink and part at ±27° (the independent clip's daughters), so the velocity angle
  // is 54°; 60 frames after the detachment give the velocity fit and the daughters' chance to
  // "split" again.
  p.sink_mm_per_frame = 0.1;
  p.apart_mm_per_frame = 0.1 * std::tan(27.0 * M_PI / 180.0);
  p.gap_mm = c.gap_mm;
  p.frames = (c.splits ? c.thinning_frames : 60) + 60;
  return p;
}

std::unique_ptr<gd::FrameSource> footage(const std::shared_ptr<const BandClip>& clip, bool h264,
                                         const gd::test::TempDir& tmp) {
  if (!h264) return gd::testing::band_source(clip);
  const std::string path = (tmp / "clip.mp4").string();
  gd::FrameSinkOptions o;
  o.fps = clip->params().fps;
  o.codec = "h264";
  auto sink = gd::create_frame_sink(path, o);
  for (int f = 0; f < clip->params().frames; ++f) sink->write(clip->render(f));
  sink->commit();
  return gd::open_frames(path);
}

// `earlier`: the call of main before the classes were scored (no closing of a sparse texture,
// no undoing of a split whose daughters join again).
Score score(const SplitClass& c, std::uint64_t seed, bool earlier = false) {
  const auto clip = std::make_shared<BandClip>(clip_params(c, seed));
  gd::test::TempDir tmp;
  auto src = footage(clip, c.h264, tmp);
  TrackerSettings s;
  s.fit.min_points = 4;
  if (earlier) {
    s.band.close_sparse_texture = false;
    s.split_rejoin_frames = 0;
  }
  gd::Calibration cal;
  cal.mm_per_px = clip->params().mm_per_px;
  cal.fps = clip->params().fps;
  const Tracker tracker(s, cal);
  TrackOptions opt;
  opt.quiet = true;
  RepetitionResult r = tracker.track(*src, {}, opt);
  analyse_repetition(r, s, cal);
  Score out;
  for (const auto& e : r.splits) {
    if (e.generation >= 2 || !c.splits) {
      ++out.false_splits;
    } else if (!out.called) {
      out.called = true;
      out.split_error = e.frame - clip->detachment_frame();
    }
  }
  if (c.splits && r.velocities.valid)
    out.angle_error = r.velocities.alpha_velocity_deg - clip->velocity_angle_deg();
  return out;
}

// The classes of the table in bench/RESULTS.md ("The split call on classes of clips").
std::vector<SplitClass> classes() {
  std::vector<SplitClass> out;
  for (double cov : {1.0, 0.8, 0.6, 0.5})
    for (int thin : {40, 160}) {
      SplitClass c;
      c.coverage = cov;
      c.thinning_frames = thin;
      std::ostringstream n;
      n << "coverage " << cov << ", thins over " << thin;
      c.name = n.str();
      out.push_back(c);
    }
  const auto at60 = [&](std::string name, auto set) {
    SplitClass c;
    c.coverage = 0.6;
    c.thinning_frames = 100;
    set(c);
    c.name = "coverage 0.6, thins over 100, " + name;
    out.push_back(c);
  };
  at60("as is", [](SplitClass&) {});
  at60("noise 20", [](SplitClass& c) { c.noise = 20; });
  at60("blur 1.2 px", [](SplitClass& c) { c.blur = 1.2; });
  at60("30 % bulk in the band", [](SplitClass& c) { c.band_bulk = 0.3; });
  at60("gradient 0.5", [](SplitClass& c) { c.gradient = 0.5; });
  at60("H.264", [](SplitClass& c) { c.h264 = true; });
  at60("0.2 mm/px", [](SplitClass& c) { c.mm_per_px = 0.2; });
  at60("0.5 mm/px", [](SplitClass& c) { c.mm_per_px = 0.5; });
  at60("all of these", [](SplitClass& c) {
    c.noise = 20;
    c.blur = 1.2;
    c.band_bulk = 0.3;
    c.gradient = 0.5;
    c.h264 = true;
  });
  // Bulk beads in front of a full droplet, as the split preset's footage shows (its call was
  // missed there with the holes closed at twice their radius).
  for (double occ : {0.15, 0.3}) {
    SplitClass c;
    c.coverage = 1.0;
    c.thinning_frames = 100;
    c.occluders = occ;
    c.name = "coverage 1, thins over 100, " + std::to_string(static_cast<int>(100 * occ)) +
             " % bulk in front";
    out.push_back(c);
  }
  for (double cov : {1.0, 0.6}) {
    SplitClass c;
    c.coverage = cov;
    c.splits = false;
    c.name = "never detaches, coverage " + std::to_string(cov).substr(0, 3);
    out.push_back(c);
  }
  return out;
}

// Seeds and classes never looked at while the call was changed (the bench's seeds were
// 101-103): sparse and degraded droplets split once, at their detachment or at most
// kEarlyDiameters droplet-particle diameters of band before it, never again, and a band that never
// thins never splits.
TEST(SplitClasses, SparseAndDegradedDropletsSplitOnceNearTheirDetachment) {
  // Bounds a little above the worst early call and velocity-angle error of the bench's classes
  // (bench/RESULTS.md, "The split call on classes of clips", where the figures and the issue's
  // missed goal are); the call before them fails these by far.
  constexpr double kEarlyDiameters = 3.0, kAngleDeg = 6.0;
  std::vector<std::pair<SplitClass, std::uint64_t>> cases;
  const auto add = [&](std::uint64_t seed, double cov, int thin, auto set) {
    SplitClass c;
    c.coverage = cov;
    c.thinning_frames = thin;
    set(c);
    cases.emplace_back(c, seed);
  };
  add(301, 1.0, 60, [](SplitClass&) {});
  add(302, 0.6, 120, [](SplitClass&) {});
  add(303, 0.5, 120, [](SplitClass& c) {
    c.noise = 20;
    c.blur = 1.0;
  });
  add(304, 0.7, 120, [](SplitClass& c) {
    c.band_bulk = 0.3;
    c.gradient = 0.4;
  });
  add(305, 0.6, 0, [](SplitClass& c) { c.splits = false; });
  add(306, 1.0, 100, [](SplitClass& c) { c.occluders = 0.3; });
  add(307, 1.0, 100, [](SplitClass& c) {
    c.occluders = 0.3;
    c.gap_mm = 1.0;
  });
  add(308, 0.6, 100, [](SplitClass& c) { c.gap_mm = 1.0; });
  for (const auto& [c, seed] : cases) {
    const Score s = score(c, seed);
    std::cout << "seed " << seed << ": split error " << s.split_error << " frames, "
              << s.false_splits << " false splits, velocity angle error " << s.angle_error
              << " deg\n";
    EXPECT_EQ(s.false_splits, 0) << "seed " << seed;
    if (!c.splits) {
      EXPECT_FALSE(s.called) << "seed " << seed;
      continue;
    }
    ASSERT_TRUE(s.called) << "seed " << seed;
    // Frames in which the band thins by one droplet-particle diameter.
    const BandClipParams p = clip_params(c, seed);
    const double per_d = p.droplet_mm / (p.band_start_mm / p.band_zero_frame);
    EXPECT_LE(s.split_error, 2) << "seed " << seed << ": late";
    EXPECT_GE(s.split_error, -kEarlyDiameters * per_d) << "seed " << seed << ": early";
    EXPECT_LT(std::abs(s.angle_error), kAngleDeg) << "seed " << seed;
  }
}

// A clip the tracker refuses (say, as two droplets in its first frame) is a result too.
std::pair<Score, std::string> attempt(const SplitClass& c, std::uint64_t seed, bool earlier) {
  try {
    return {score(c, seed, earlier), {}};
  } catch (const std::exception& e) {
    return {Score{}, e.what()};
  }
}

std::string cell(const SplitClass& c, const Score& s) {
  if (!c.splits) return "–";
  if (!s.called) return "none";
  std::ostringstream o;
  o << std::showpos << s.split_error;
  return o.str();
}

// Prints the table of bench/RESULTS.md (and GD_SPLIT_CLASSES=FILE.csv writes every score): run
// with test_tracking --gtest_also_run_disabled_tests --gtest_filter=SplitClassesBench.*
TEST(SplitClassesBench, DISABLED_Table) {
  const std::vector<std::uint64_t> seeds = {101, 102, 103};
  std::unique_ptr<std::ofstream> csv;
  if (const char* f = std::getenv("GD_SPLIT_CLASSES")) csv = std::make_unique<std::ofstream>(f);
  if (csv)
    *csv << "class,tracker,seed,called,split_error_frames,false_splits,angle_error_deg,error\n";
  std::cout << "| class | split error (frames), earlier / now | false splits, earlier / now "
               "| velocity angle error (deg), earlier / now |\n|---|---|---|---|\n";
  for (const SplitClass& c : classes()) {
    std::string err[2], ang[2];
    int falses[2] = {0, 0};
    for (int now = 0; now < 2; ++now)
      for (std::uint64_t seed : seeds) {
        const auto [s, failure] = attempt(c, seed, now == 0);
        falses[now] += s.false_splits;
        const std::string sep = err[now].empty() ? "" : ", ";
        err[now] += sep + (failure.empty() ? cell(c, s) : std::string("error"));
        std::ostringstream a;
        a << std::fixed << std::setprecision(1) << s.angle_error;
        ang[now] += sep + (failure.empty() ? a.str() : std::string("error"));
        if (csv)
          *csv << '"' << c.name << "\"," << (now ? "now" : "earlier") << ',' << seed << ','
               << s.called << ',' << s.split_error << ',' << s.false_splits << ',' << s.angle_error
               << ",\"" << failure << "\"\n";
      }
    std::cout << "| " << c.name << " | " << err[0] << " / " << err[1] << " | " << falses[0] << " / "
              << falses[1] << " | " << (c.splits ? ang[0] + " / " + ang[1] : "–") << " |"
              << std::endl;
  }
}

}  // namespace
