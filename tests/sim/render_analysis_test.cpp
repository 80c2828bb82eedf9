// The analysis tools on rendered clips: `piv` recovers a rigid translation of the packing,
// `track` the ground-truth leading edges; the CLI end to end (a DEM run filmed while it runs
// and afterwards, 16-bit footage through `frames`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/frame_source.hpp"
#include "piv/multipass.hpp"
#include "sim/render/clip_recorder.hpp"
#include "sim/render/ground_truth.hpp"
#include "tests/sim/render_fixtures.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/tracker.hpp"

namespace gd::sim::render {
namespace {

namespace fs = std::filesystem;
using gd::sim::test::FakeRun;
using gd::test::TempDir;

constexpr double kBulkR = 0.85e-3, kDropR = 0.55e-3;

// A front layer of bulk beads (hard discs at 50 % area fraction) moving rigidly by (u, v)
// px/frame in the image at `scale` mm/px and 50 Hz.
FakeRun translated_packing(double u_px, double v_px, double scale, std::uint64_t seed) {
  FakeRun r;
  r.width = 0.12;
  r.height = 0.12;
  const double ux = u_px * scale * 1e-3 * 50, uy = -v_px * scale * 1e-3 * 50;  // y up in the bed
  const auto discs = gd::sim::test::random_discs(0.001, 0.119, 0.001, 0.119, 2 * kBulkR, 0.5, seed);
  for (std::size_t i = 0; i < discs.size(); ++i) {
    r.radius.push_back(kBulkR);
    r.type.push_back(0);
  }
  for (int k = 0; k < 3; ++k) {
    const double t = 0.02 * k;
    r.times.push_back(t);
    std::vector<double> x, v;
    for (const auto& d : discs) {
      x.insert(x.end(), {d[0] + ux * t, d[1] + uy * t, kBulkR});
      v.insert(v.end(), {ux, uy, 0.0});
    }
    r.x.push_back(x);
    r.v.push_back(v);
  }
  return r;
}

TEST(RenderAnalysis, PivRecoversARigidTranslationWithin005Px) {
  const double scale = 0.39;
  struct Case {
    double u, v;
    std::uint64_t seed;
  };
  for (const Case c : {Case{0.3, -0.7, 1}, Case{1.25, 0.5, 2}, Case{-2.6, 1.9, 3}}) {
    SCOPED_TRACE("translation (" + std::to_string(c.u) + ", " + std::to_string(c.v) + ") px");
    TempDir dir;
    write_run(dir / "run.h5", translated_packing(c.u, c.v, scale, c.seed));
    ClipOptions o;
    o.output = dir / "clip.avi";
    o.truth = dir / "truth.h5";
    o.camera.mm_per_px = scale;
    o.quiet = true;
    o.camera.exposure_s = 0;
    render_run(dir / "run.h5", o);
    auto src = open_frames(o.output.string());
    const auto a = src->next(), b = src->next();
    ASSERT_TRUE(a && b);
    const piv::PivEngine piv(a->image.size(), piv::PivSettings{});
    const piv::VectorField f = piv.process(a->image, b->image);
    const TruthReader t(o.truth);
    // The truth is binned on piv's own grid.
    ASSERT_EQ(t.grid_x(), f.x);
    ASSERT_EQ(t.grid_y(), f.y);
    const cv::Mat tu = t.bulk_u(0), tv = t.bulk_v(0);
    double su = 0, sv = 0, n = 0, worst = 0;
    const double border = 32 + 3;  // windows the packing's edge enters
    for (int j = 0; j < f.ny(); ++j)
      for (int i = 0; i < f.nx(); ++i) {
        if (f.x[static_cast<std::size_t>(i)] < border ||
            f.y[static_cast<std::size_t>(j)] < border ||
            f.x[static_cast<std::size_t>(i)] > a->image.cols - border ||
            f.y[static_cast<std::size_t>(j)] > a->image.rows - border)
          continue;
        const std::size_t k = f.index(i, j);
        EXPECT_NEAR(tu.at<double>(j, i), c.u, 1e-6);
        EXPECT_NEAR(tv.at<double>(j, i), c.v, 1e-6);
        if (f.flag[k] != piv::VectorFlag::Valid) continue;
        su += f.u[k] - c.u;
        sv += f.v[k] - c.v;
        worst = std::max({worst, std::abs(f.u[k] - c.u), std::abs(f.v[k] - c.v)});
        ++n;
      }
    ASSERT_GT(n, 100);
    std::printf(
        "piv on a rigid translation (%.2f, %.2f) px: mean error (%.4f, %.4f) px, worst %.3f px, %d "
        "vectors\n",
        c.u, c.v, su / n, sv / n, worst, static_cast<int>(n));
    EXPECT_LT(std::abs(su / n), 0.05) << "mean u error";
    EXPECT_LT(std::abs(sv / n), 0.05) << "mean v error";
    EXPECT_LT(worst, 0.25) << "worst vector";
  }
}

// A droplet of white beads (two layers) sinking and spreading through the bulk.
FakeRun sinking_droplet(double a0, double b0, double sink, double spread, int frames,
                        std::uint64_t seed) {
  FakeRun r;
  r.width = 0.1;
  r.height = 0.08;
  const double xc = 0.05, yc = 0.055;
  std::vector<std::array<double, 3>> drop;
  const double p = 2 * kDropR, h = p * std::sqrt(3.0) / 2;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jit(-0.04 * p, 0.04 * p);
  for (int layer = 0; layer < 2; ++layer)
    for (double y = -b0; y <= b0; y += h)
      for (double x = -a0 + (std::lround((y + b0) / h) % 2) * p / 2 + layer * p / 2; x <= a0;
           x += p)
        if ((x * x) / (a0 * a0) + (y * y) / (b0 * b0) <= 1)
          drop.push_back({x + jit(rng), y + jit(rng), kDropR + layer * 0.9e-3});
  const auto bulk = gd::sim::test::random_discs(0.001, 0.099, 0.001, 0.079, 2 * kBulkR, 0.5, seed);
  for (std::size_t i = 0; i < drop.size(); ++i) {
    r.radius.push_back(kDropR);
    r.type.push_back(1);
  }
  for (std::size_t i = 0; i < bulk.size(); ++i) {
    r.radius.push_back(kBulkR);
    r.type.push_back(0);
  }
  for (int k = 0; k < frames; ++k) {
    const double t = 0.02 * k, s = 1 + spread * t, cy = yc - sink * t;
    r.times.push_back(t);
    std::vector<double> x;
    for (const auto& d : drop) x.insert(x.end(), {xc + d[0] * s, cy + d[1], d[2]});
    for (const auto& q : bulk) {
      // Bulk beads the droplet covers are pushed back out of the camera's layer.
      const double ex = (q[0] - xc) / (a0 * s + 2 * kBulkR), ey = (q[1] - cy) / (b0 + 2 * kBulkR);
      x.insert(x.end(), {q[0], q[1], ex * ex + ey * ey <= 1 ? 8e-3 : kBulkR});
    }
    r.x.push_back(x);
  }
  return r;
}

TEST(RenderAnalysis, TrackRecoversTheTruthLeadingEdgesWithinOneSlice) {
  struct Case {
    double a, b, sink, spread, scale;
    std::uint64_t seed;
  };
  for (const Case c :
       {Case{0.010, 0.006, 0.010, 0.8, 0.39, 1}, Case{0.008, 0.005, 0.015, 1.2, 0.3, 2},
        Case{0.012, 0.004, 0.008, 0.5, 0.39, 3}}) {
    SCOPED_TRACE("droplet " + std::to_string(c.a * 2e3) + " mm at " + std::to_string(c.scale) +
                 " mm/px");
    TempDir dir;
    write_run(dir / "run.h5", sinking_droplet(c.a, c.b, c.sink, c.spread, 24, c.seed));
    ClipOptions o;
    o.output = dir / "clip.avi";
    o.truth = dir / "truth.h5";
    o.camera.mm_per_px = c.scale;
    o.camera.exposure_s = 0;
    o.quiet = true;
    render_run(dir / "run.h5", o);
    tracking::TrackerSettings ts;
    Calibration cal;
    cal.mm_per_px = c.scale;
    cal.fps = 50;
    const tracking::Tracker tracker(ts, cal);
    auto src = open_frames(o.output.string());
    tracking::TrackOptions ro;
    ro.quiet = true;
    const auto res = tracker.track(*src, {}, ro);
    const TruthReader t(o.truth);
    ASSERT_EQ(static_cast<long>(res.records.size()), t.frames());
    int compared = 0;
    double worst = 0;
    for (const auto& rec : res.records) {
      const auto e = t.edges(rec.frame);
      ASSERT_FALSE(std::isnan(e[0])) << "frame " << rec.frame;
      if (!rec.usable()) continue;
      EXPECT_LE(std::abs(rec.left.px.x - e[0]), 5.0) << "frame " << rec.frame;
      EXPECT_LE(std::abs(rec.left.px.y - e[1]), 5.0) << "frame " << rec.frame;
      EXPECT_LE(std::abs(rec.right.px.x - e[2]), 5.0) << "frame " << rec.frame;
      EXPECT_LE(std::abs(rec.right.px.y - e[3]), 5.0) << "frame " << rec.frame;
      worst = std::max({worst, std::abs(rec.left.px.x - e[0]), std::abs(rec.left.px.y - e[1]),
                        std::abs(rec.right.px.x - e[2]), std::abs(rec.right.px.y - e[3])});
      ++compared;
    }
    std::printf("track against the truth edges: worst deviation %.2f px over %d frames\n", worst,
                compared);
    EXPECT_GE(compared, 20);
  }
}

// data_samples/sim_clip (a DEM run filmed while it ran, data_samples/sim_clip/regenerate.sh):
// `track` finds its truth edges within one slice, `piv` its truth displacement.
TEST(RenderAnalysis, DataSampleClipAgreesWithItsTruth) {
  const fs::path dir = gd::test::source_dir() / "data_samples/sim_clip";
  const TruthReader t(dir / "truth.h5");
  Calibration cal;
  cal.mm_per_px = 0.13;
  cal.fps = 50;
  const tracking::Tracker tracker(tracking::TrackerSettings{}, cal);
  auto src = open_frames((dir / "clip.avi").string());
  tracking::TrackOptions ro;
  ro.quiet = true;
  const auto res = tracker.track(*src, {}, ro);
  ASSERT_EQ(static_cast<long>(res.records.size()), t.frames());
  double worst = 0, worst_left_y = 0;
  int compared = 0;
  for (const auto& rec : res.records) {
    if (!rec.usable()) continue;
    const auto e = t.edges(rec.frame);
    worst = std::max({worst, std::abs(rec.left.px.x - e[0]), std::abs(rec.right.px.x - e[2]),
                      std::abs(rec.right.px.y - e[3])});
    // A white tracer touches this droplet's lower left edge: the tracker's region takes it in
    // (its opening does not remove it at 0.13 mm/px), so its left edge lies one tracer lower
    // than the droplet beads' (13 px = one 1.7 mm bead). The truth is the particles'.
    worst_left_y = std::max(worst_left_y, std::abs(rec.left.px.y - e[1]));
    ++compared;
  }
  std::printf(
      "data sample: track against truth, worst %.2f px (left edge's y: %.2f px) over %d "
      "frames\n",
      worst, worst_left_y, compared);
  EXPECT_GE(compared, t.frames() - 2);
  EXPECT_LE(worst, 5.0);
  EXPECT_LE(worst_left_y, 1.7 / 0.13 + 5.0);
  // PIV of the first pair against the truth where a window sees mostly bulk beads.
  auto frames = open_frames((dir / "clip.avi").string());
  const auto a = frames->next(), b = frames->next();
  ASSERT_TRUE(a && b);
  const piv::PivEngine piv(a->image.size(), piv::PivSettings{});
  const piv::VectorField f = piv.process(a->image, b->image);
  const cv::Mat tu = t.bulk_u(0), tv = t.bulk_v(0), np = t.bulk_pixels(0);
  std::vector<double> err;
  for (int j = 0; j < f.ny(); ++j)
    for (int i = 0; i < f.nx(); ++i) {
      const std::size_t k = f.index(i, j);
      if (f.flag[k] != piv::VectorFlag::Valid || np.at<std::int32_t>(j, i) < 0.8 * 32 * 32)
        continue;
      err.push_back(std::hypot(f.u[k] - tu.at<double>(j, i), f.v[k] - tv.at<double>(j, i)));
    }
  ASSERT_GT(err.size(), 20u);
  std::sort(err.begin(), err.end());
  const double med = err[err.size() / 2];
  std::printf("data sample: piv against truth, median error %.3f px over %zu windows\n", med,
              err.size());
  EXPECT_LT(med, 0.3);
}

std::string sim_tool() {
  return gd::test::tool("sim").string();
}

// A small DEM-only bed with a droplet, filmed while it runs and again from its run file.
TEST(RenderAnalysis, SimRunRendersWhileRunningAndSimRenderFromTheFile) {
  TempDir dir;
  {
    std::ofstream f(dir / "bed.toml");
    f << "[run]\nduration = 0.06\n"
         "[box]\nwidth = 0.030\nheight = 0.05\nthickness = 0.004\n"
         "[vibration]\namplitude = 0.001\nfrequency = 10\n"
         "[packing]\nmethod = \"lattice\"\nheight = 0.030\n"
         "[output]\nsnapshot_interval = 0.01\ncheckpoint_interval = 0.05\n";
  }
  const auto r = gd::test::run_command(
      sim_tool() + " -q run " + (dir / "bed.toml").string() + " -o " + (dir / "run.h5").string() +
      " --render " + (dir / "live.avi").string() + " --truth " + (dir / "live_truth.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto live = open_frames((dir / "live.avi").string());
  EXPECT_EQ(live->size(), 3);  // 50 Hz over 0.06 s with 2 ms exposures: t = 1, 21, 41 ms
  const TruthReader lt(dir / "live_truth.h5");
  EXPECT_EQ(lt.frames(), 3);
  const auto r2 = gd::test::run_command(sim_tool() + " -q render " + (dir / "run.h5").string() +
                                        " -o " + (dir / "frames.tif").string() +
                                        " --bits 16 --truth " + (dir / "truth.h5").string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  auto tif = open_frames((dir / "frames.tif").string());
  EXPECT_EQ(tif->size(), 3);
  // 16-bit through `frames`: converted to a PNG folder and read back unchanged.
  const auto r3 =
      gd::test::run_command(gd::test::tool("frames").string() + " -q " +
                            (dir / "frames.tif").string() + " --convert " + (dir / "png").string());
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  auto png = open_frames((dir / "png").string());
  tif = open_frames((dir / "frames.tif").string());
  long n = 0;
  while (auto a = tif->next()) {
    const auto b = png->next();
    ASSERT_TRUE(b);
    EXPECT_EQ(a->image.depth(), CV_16U);
    EXPECT_EQ(b->image.depth(), CV_16U);
    EXPECT_EQ(cv::norm(a->image, b->image, cv::NORM_INF), 0.0);
    ++n;
  }
  EXPECT_EQ(n, 3);
  // Errors: one line naming the file, nothing left under the output name.
  const auto bad = gd::test::run_command(sim_tool() + " render " + (dir / "nothing.h5").string() +
                                         " -o " + (dir / "bad.avi").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("sim: error: "), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad.avi"));
}

}  // namespace
}  // namespace gd::sim::render
