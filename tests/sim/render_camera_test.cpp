// The simulator's camera on packings whose bead positions are known exactly: the droplet mask
// against the beads' projected area, the tracers, the container's vibration, determinism.
#include <omp.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calibration.hpp"
#include "core/csv_writer.hpp"
#include "core/frame_source.hpp"
#include "sim/render/clip_recorder.hpp"
#include "sim/render/frame_renderer.hpp"
#include "sim/render/ground_truth.hpp"
#include "tests/sim/render_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace gd::sim::render {
namespace {

namespace fs = std::filesystem;
using gd::sim::test::FakeRun;
using gd::test::TempDir;

constexpr double kBulkR = 0.85e-3, kDropR = 0.55e-3;

// A front layer of bulk discs with a square patch of droplet beads on a lattice loose enough
// that none overlap in projection; `frames` snapshots 0.02 s apart, everything moving by
// (ux, uy) [m/s].
FakeRun patch_run(double drop_r, int frames, double ux, double uy, std::uint64_t seed) {
  FakeRun r;
  r.width = 0.08;
  r.height = 0.06;
  const double cx = 0.04, cy = 0.03, half = 0.012, pitch = 2.6 * drop_r;
  std::vector<double> x0;
  for (double y = cy - half; y <= cy + half; y += pitch)
    for (double x = cx - half; x <= cx + half; x += pitch) {
      r.radius.push_back(drop_r);
      r.type.push_back(1);
      x0.insert(x0.end(), {x, y, drop_r});
    }
  for (const auto& p :
       gd::sim::test::random_discs(0.002, 0.078, 0.002, 0.058, 2 * kBulkR, 0.5, seed)) {
    if (std::abs(p[0] - cx) < half + 2 * kBulkR && std::abs(p[1] - cy) < half + 2 * kBulkR)
      continue;
    r.radius.push_back(kBulkR);
    r.type.push_back(0);
    x0.insert(x0.end(), {p[0], p[1], kBulkR});
  }
  const std::size_t n = r.radius.size();
  for (int k = 0; k < frames; ++k) {
    const double t = 0.02 * k;
    r.times.push_back(t);
    std::vector<double> x = x0, v(3 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      x[3 * i] += ux * t;
      x[3 * i + 1] += uy * t;
      v[3 * i] = ux;
      v[3 * i + 1] = uy;
    }
    r.x.push_back(x);
    r.v.push_back(v);
  }
  return r;
}

ClipOptions options(const fs::path& dir, double scale) {
  ClipOptions o;
  o.output = dir / "clip.avi";
  o.truth = dir / "truth.h5";
  o.camera.mm_per_px = scale;
  o.camera.exposure_s = 0;
  o.camera.sensor.noise_sigma = 2;
  o.quiet = true;
  return o;
}

// The truth mask and the bright pixels of the frame both cover the droplet beads' projected
// area (N π r²) within 5 %, at several scales and bead sizes.
TEST(RenderCamera, DropletMaskMatchesProjectedArea) {
  for (const double scale : {0.39, 0.2, 0.1})
    for (const double r : {kDropR, kBulkR}) {
      SCOPED_TRACE("scale " + std::to_string(scale) + " mm/px, bead radius " + std::to_string(r));
      TempDir dir;
      write_run(dir / "run.h5", patch_run(r, 2, 0, 0, 3));
      ClipOptions o = options(dir.path(), scale);
      o.camera.tracer_fraction = 0;  // white = droplet
      o.camera.max_frames = 1;
      render_run(dir / "run.h5", o);
      const TruthReader t(o.truth);
      const cv::Mat mask = t.droplet_mask(0);
      const auto beads = t.droplet_px(0);
      const double k = 1.0 / scale;  // px per mm
      const double area = beads.size() * M_PI * (r * 1e3 * k) * (r * 1e3 * k);
      EXPECT_NEAR(cv::countNonZero(mask) / area, 1.0, 0.05);
      auto src = open_frames(o.output.string());
      const auto f = src->next();
      ASSERT_TRUE(f);
      // In the frame: bright pixels over the patch (no bulk bead there), at half the contrast
      // between the background and the droplet beads' edge.
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (const auto& b : beads) {
        x0 = std::min(x0, b.x), x1 = std::max(x1, b.x), y0 = std::min(y0, b.y),
        y1 = std::max(y1, b.y);
      }
      const double reach = r * 1e3 * k + 2;
      const cv::Rect patch(
          cv::Point(static_cast<int>(x0 - reach), static_cast<int>(y0 - reach)),
          cv::Point(static_cast<int>(x1 + reach) + 1, static_cast<int>(y1 + reach) + 1));
      const Appearance a = Appearance::front_light();
      const double lxy = std::hypot(a.light_x, a.light_y),
                   l = std::hypot(lxy, a.light_z);  // mean of max(0, n·L) around the outline
      const double rim =
          a.droplet.level * (1 - a.droplet.shading + a.droplet.shading * lxy / (M_PI * l));
      cv::Mat bright;
      cv::threshold(f->image(patch), bright, 0.5 * (a.background + rim), 255, cv::THRESH_BINARY);
      EXPECT_NEAR(cv::countNonZero(bright) / area, 1.0, 0.05);
    }
}

// Exactly round(f·N) of the bulk are tracers, the same ids in every frame; the tracers the
// camera sees are the same fraction of the bulk it sees (within counting noise).
TEST(RenderCamera, TracerFractionIsExactAndPersists) {
  for (const double f : {0.1, 0.05, 0.3}) {
    SCOPED_TRACE("fraction " + std::to_string(f));
    std::vector<std::int32_t> type(20000, 0);
    for (std::size_t i = 0; i < 500; ++i) type[i] = 1;
    const auto a = assign_kinds(type, 1, f, 7), b = assign_kinds(type, 1, f, 7);
    EXPECT_EQ(a, b);
    const auto tracers = std::count(a.begin(), a.end(), BeadKind::Tracer);
    EXPECT_NEAR(static_cast<double>(tracers) / 19500.0, f, 0.01 * f);
    EXPECT_EQ(std::count(a.begin(), a.end(), BeadKind::Droplet), 500);
    const auto c = assign_kinds(type, 1, f, 8);
    EXPECT_NE(a, c) << "another seed chooses other tracers";
  }
  // Over a clip of a moving bed: the seen bulk beads' tracer share stays at the setting.
  TempDir dir;
  write_run(dir / "run.h5", patch_run(kDropR, 8, 0.01, -0.02, 5));
  ClipOptions o = options(dir.path(), 0.2);
  render_run(dir / "run.h5", o);
  const TruthReader t(o.truth);
  const auto kinds = t.kinds();
  for (long k = 0; k < t.frames(); ++k) {
    // Every bulk bead is seen in this front-layer packing: the seen share is the global one.
    const auto tr = std::count(kinds.begin(), kinds.end(), BeadKind::Tracer);
    const auto bulk = tr + std::count(kinds.begin(), kinds.end(), BeadKind::Bulk);
    EXPECT_NEAR(static_cast<double>(tr) / bulk, 0.1, 0.001);
  }
  EXPECT_EQ(t.frames(), 8);
}

// Vibrating container, camera fixed in the lab: the bottom wall's edge in the image moves by
// A sin 2πft (to a small fraction of a pixel), at several amplitudes and frequencies.
TEST(RenderCamera, VibratingEmptyBedMovesTheWallsByASin2PiFt) {
  for (const auto& [A, freq] : {std::pair{1e-3, 10.0}, std::pair{0.5e-3, 20.0}}) {
    SCOPED_TRACE("A " + std::to_string(A) + " m, f " + std::to_string(freq) + " Hz");
    TempDir dir;
    FakeRun r;
    r.width = 0.03;
    r.height = 0.02;
    r.amplitude = A;
    r.frequency = freq;
    r.radius = {kBulkR};
    r.type = {0};
    for (int k = 0; k <= 20; ++k) {
      r.times.push_back(0.004 * k);
      r.x.push_back({0.015, 0.01, 0.005});  // one bead, behind the camera layer
      r.v.push_back({0, 0, 0});
    }
    write_run(dir / "run.h5", r);
    ClipOptions o = options(dir.path(), 0.1);
    o.truth.clear();
    o.camera.margin_mm = 3;
    o.camera.fps = 250;
    o.camera.sensor.noise_sigma = 0;
    o.output = dir / "frames.tif";
    render_run(dir / "run.h5", o);
    auto src = open_frames(o.output.string());
    const Appearance look = Appearance::front_light();
    long k = 0;
    while (auto f = src->next()) {
      // Share of each row inside the container, from the column-mean of the middle columns.
      cv::Mat col;
      cv::reduce(f->image(cv::Rect(100, 0, 100, f->image.rows)), col, 1, cv::REDUCE_AVG, CV_64F);
      double outside_rows = 0;  // below the bottom: rows of wall, counted in fractions
      for (int y = f->image.rows / 2; y < f->image.rows; ++y)
        outside_rows += (col.at<double>(y) - look.background) / (look.wall - look.background);
      const double t = 0.004 * k;
      const double expected = (3e-3 + A * std::sin(2 * M_PI * freq * t)) / 1e-4;
      EXPECT_NEAR(outside_rows, expected, 0.05) << "frame " << k;
      ++k;
    }
    EXPECT_EQ(k, 21);
  }
}

// One white bead in an empty front layer; returns the first frame rendered at time t (or the
// frame nearest t at the given exposure).
cv::Mat single_bead_frame(
    const fs::path& dir, double exposure, double t_frame,
    const std::function<void(double, double&, double&, double&, double&)>& path) {
  FakeRun r;
  r.width = 0.02;
  r.height = 0.02;
  r.radius = {kDropR};
  r.type = {1};
  for (int k = 0; k <= 2; ++k) {
    double x, y, vx, vy;
    path(0.02 * k, x, y, vx, vy);
    r.times.push_back(0.02 * k);
    r.x.push_back({x, y, kDropR});
    r.v.push_back({vx, vy, 0});
  }
  write_run(dir / "run.h5", r);
  ClipOptions o = options(dir, 0.1);
  o.truth.clear();
  o.output = dir / "one.tif";
  o.camera.sensor.noise_sigma = 0;
  o.camera.sensor.depth = CV_16U;  // rounding to 8 bit would cut the streak's faint tails
  o.camera.exposure_s = exposure;
  o.camera.t_start = t_frame;
  o.camera.max_frames = 1;
  render_run(dir / "run.h5", o);
  auto src = open_frames(o.output.string());
  cv::Mat img;
  src->next()->image.convertTo(img, CV_64F, 1.0 / 257.0);
  return img - Appearance::front_light().background;
}

cv::Point2d centroid(const cv::Mat& m, double& var_x) {
  const cv::Moments mo = cv::moments(m);
  const cv::Point2d c(mo.m10 / mo.m00, mo.m01 / mo.m00);
  var_x = mo.mu20 / mo.m00;
  return c;
}

// Motion blur integrates the motion over the exposure: a bead moving L px during the exposure
// keeps its centroid and gains the variance of the S sub-step positions, L²(1 − 1/S²)/12.
TEST(RenderCamera, MotionBlurIntegratesTheMotionOverTheExposure) {
  for (const double v : {0.1, 0.25, 0.6}) {
    SCOPED_TRACE("speed " + std::to_string(v) + " m/s");
    const auto line = [v](double t, double& x, double& y, double& vx, double& vy) {
      x = 0.006 + v * t;
      y = 0.01;
      vx = v;
      vy = 0;
    };
    TempDir a, b;
    const double e = 0.004, t = 0.02;
    double var_sharp = 0, var_blur = 0;
    const cv::Point2d cs = centroid(single_bead_frame(a.path(), 0, t, line), var_sharp);
    const cv::Point2d cb = centroid(single_bead_frame(b.path(), e, t, line), var_blur);
    const double L = v * e / 1e-4;  // px
    const int S = static_cast<int>(std::ceil(L / 0.5 - 1e-9));
    EXPECT_NEAR(cb.x, cs.x, 0.02);
    EXPECT_NEAR(cb.y, cs.y, 0.02);
    // A sampled bead's own second moment changes with its sub-pixel phase by a few 0.01 px²,
    // hence the absolute part of the tolerance.
    EXPECT_NEAR(var_blur - var_sharp, L * L * (1 - 1.0 / (S * S)) / 12, 0.03 * L * L / 12 + 0.06);
  }
}

// Between snapshots the beads follow their paths (cubic Hermite through positions and
// velocities), not the chord: a bead falling freely is where it really is halfway between two
// snapshots (the chord would put it a·Δt²/8 = 2.5 px off).
TEST(RenderCamera, PositionsBetweenSnapshotsFollowThePath) {
  const double g = 5.0;
  const auto fall = [g](double t, double& x, double& y, double& vx, double& vy) {
    x = 0.006 + 0.1 * t;
    y = 0.015 - 0.5 * g * t * t;
    vx = 0.1;
    vy = -g * t;
  };
  for (const double t : {0.01, 0.025, 0.033}) {
    SCOPED_TRACE("t " + std::to_string(t));
    double x, y, vx, vy;
    fall(t, x, y, vx, vy);
    const auto still = [&](double, double& px, double& py, double& pvx, double& pvy) {
      px = x, py = y, pvx = 0, pvy = 0;
    };
    TempDir a, b;
    double va = 0, vb = 0;
    const cv::Point2d moving = centroid(single_bead_frame(a.path(), 0, t, fall), va);
    const cv::Point2d ref = centroid(single_bead_frame(b.path(), 0, t, still), vb);
    EXPECT_NEAR(moving.x, ref.x, 0.03);
    EXPECT_NEAR(moving.y, ref.y, 0.03);
  }
}

// The same run gives the same frames and truth bit for bit, with 1 or 2 threads.
TEST(RenderCamera, BitIdenticalAcrossRunsAndThreads) {
  TempDir dir;
  write_run(dir / "run.h5", patch_run(kDropR, 4, 0.03, 0.01, 9));
  std::vector<std::vector<cv::Mat>> clips;
  std::vector<std::vector<double>> edges;
  for (const int threads : {1, 2, 2}) {
    omp_set_num_threads(threads);
    ClipOptions o = options(dir.path(), 0.2);
    const fs::path sub = dir / ("t" + std::to_string(clips.size()));
    fs::create_directory(sub);
    o.output = sub / "clip.tif";
    o.truth = sub / "truth.h5";
    o.camera.exposure_s = 0.004;  // blurred: the sub-steps must agree as well
    o.camera.substeps = 3;
    render_run(dir / "run.h5", o);
    auto src = open_frames(o.output.string());
    clips.emplace_back();
    while (auto f = src->next()) clips.back().push_back(f->image.clone());
    const TruthReader t(o.truth);
    std::vector<double> all;
    for (long k = 0; k < t.frames(); ++k) {
      const cv::Mat u = t.bulk_u(k);
      all.insert(all.end(), u.begin<double>(), u.end<double>());
    }
    edges.push_back(all);
  }
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_EQ(clips[0].size(), 3u);
  for (std::size_t c = 1; c < clips.size(); ++c) {
    ASSERT_EQ(clips[c].size(), clips[0].size());
    for (std::size_t k = 0; k < clips[0].size(); ++k)
      EXPECT_EQ(cv::norm(clips[c][k], clips[0][k], cv::NORM_INF), 0.0) << "frame " << k;
    ASSERT_EQ(edges[c].size(), edges[0].size());
    EXPECT_EQ(std::memcmp(edges[c].data(), edges[0].data(), edges[0].size() * sizeof(double)), 0);
  }
}

}  // namespace
}  // namespace gd::sim::render

namespace gd::sim::render {
namespace {

// The clip carries its camera's calibration in a sidecar beside it (the clip's name +
// .calibration.toml), landing with the clip, so the tools need no --scale or --fps retyped.
TEST(RenderCamera, TheClipCarriesItsCalibrationInASidecar) {
  TempDir dir;
  write_run(dir / "run.h5", patch_run(kDropR, 2, 0, 0, 3));
  for (const double scale : {0.39, 0.13}) {
    ClipOptions o = options(dir.path(), scale);
    o.camera.fps = 40;
    o.camera.max_frames = 2;
    render_run(dir / "run.h5", o);
    const auto c = Calibration::from_toml((dir / "clip.avi.calibration.toml").string());
    EXPECT_DOUBLE_EQ(c.mm_per_px, scale);
    EXPECT_DOUBLE_EQ(c.fps, 40);
    const auto r = gd::test::run_command(gd::test::tool("frames").string() + " -q " +
                                         (dir / "clip.avi").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"mm_per_px\": " + gd::format_number(scale)), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace gd::sim::render
