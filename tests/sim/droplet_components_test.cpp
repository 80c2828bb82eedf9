// The split truth (sim/render/droplet_components.hpp): the droplet beads' contact graph against a
// brute-force graph on random clouds of several sizes and densities, two blobs parted by gaps on
// either side of the joining distance, shed beads that are no daughters, and the persistence rule
// of the detachment time.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "sim/render/clip_recorder.hpp"
#include "sim/render/droplet_components.hpp"
#include "sim/render/ground_truth.hpp"
#include "tests/sim/render_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace gd::sim::render {
namespace {

struct Cloud {
  std::vector<double> xyz, radius;
  std::vector<std::int32_t> ids;
  void add(double x, double y, double z, double r) {
    xyz.insert(xyz.end(), {x, y, z});
    radius.push_back(r);
    ids.push_back(static_cast<std::int32_t>(radius.size() - 1));
  }
};

// Components of the graph by testing every pair.
int brute_components(const Cloud& c, double gap, std::vector<int>& root) {
  const std::size_t n = c.ids.size();
  root.resize(n);
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](int i) {
    while (root[static_cast<std::size_t>(i)] != i) i = root[static_cast<std::size_t>(i)];
    return i;
  };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      double d2 = 0;
      for (std::size_t d = 0; d < 3; ++d) {
        const double dx = c.xyz[3 * a + d] - c.xyz[3 * b + d];
        d2 += dx * dx;
      }
      const double reach = c.radius[a] + c.radius[b] + gap;
      if (d2 <= reach * reach)
        root[static_cast<std::size_t>(find(static_cast<int>(a)))] = find(static_cast<int>(b));
    }
  int k = 0;
  for (std::size_t a = 0; a < n; ++a) {
    root[a] = find(static_cast<int>(a));
    if (root[a] == static_cast<int>(a)) ++k;
  }
  return k;
}

TEST(DropletComponents, MatchTheBruteForceGraphOnRandomClouds) {
  // Sizes, densities and a size spread; seeds not tuned on.
  const std::uint64_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  for (const int n : {1, 2, 50, 400, 1500})
    for (const double box_per_bead : {1.2e-3, 2.0e-3, 3.5e-3}) {
      Cloud c;
      const double side = box_per_bead * std::cbrt(static_cast<double>(n));
      std::uniform_real_distribution<double> u(-side / 2, side / 2), r(0.45e-3, 0.6e-3);
      for (int i = 0; i < n; ++i) c.add(u(rng) + 0.1, u(rng) + 0.2, 0.3 * u(rng) + 0.005, r(rng));
      ComponentSettings s;
      s.min_fraction = 0;  // count every component
      const auto dc = droplet_components(c.xyz, c.radius, c.ids, s);
      std::vector<int> root;
      const double rmin = *std::min_element(c.radius.begin(), c.radius.end());
      const int k = brute_components(c, s.gap_fraction * 2 * rmin, root);
      EXPECT_EQ(dc.daughters, k) << n << " beads, " << box_per_bead;
      // Same partition: beads share a label exactly when they share a root.
      for (std::size_t a = 0; a < c.ids.size(); ++a)
        for (std::size_t b = a + 1; b < std::min<std::size_t>(c.ids.size(), a + 40); ++b)
          EXPECT_EQ(dc.label[a] == dc.label[b], root[a] == root[b]);
    }
}

// A jittered close-packed slab of droplet beads (the thin bed: 9 layers deep), x in [x0, x1].
void slab(Cloud& c, double x0, double x1, double y0, double y1, std::mt19937_64& rng) {
  const double d = 1.1e-3;
  std::uniform_real_distribution<double> j(-0.03 * d, 0.03 * d);
  for (double z = d / 2; z < 0.01; z += d)
    for (double y = y0 + d / 2; y < y1; y += d)
      for (double x = x0 + d / 2; x <= x1 - d / 2 + 1e-12; x += d)
        c.add(x + j(rng), y + j(rng), z, d / 2);
}

TEST(DropletComponents, TwoBlobsAreTwoDaughtersOnlyWhenTheGapExceedsTheJoiningDistance) {
  std::mt19937_64 rng(11);
  const double d = 1.1e-3, join = 0.25 * d;
  for (const double gap_over_d : {0.0, 0.1, 0.2, 0.4, 1.0, 3.0}) {
    Cloud c;
    slab(c, 0.0, 0.011, 0.0, 0.006, rng);
    slab(c, 0.011 + gap_over_d * d, 0.022 + gap_over_d * d, 0.0, 0.006, rng);
    const auto dc = droplet_components(c.xyz, c.radius, c.ids);
    // Jitter moves surfaces by at most 0.06 d per pair: the answer is certain outside it.
    if (gap_over_d * d < join - 0.06 * d) {
      EXPECT_EQ(dc.daughters, 1) << gap_over_d;
    }
    if (gap_over_d * d > join + 0.06 * d) {
      EXPECT_EQ(dc.daughters, 2) << gap_over_d;
      EXPECT_NEAR(dc.largest, 0.5, 0.05);
      EXPECT_NEAR(dc.second, 0.5, 0.05);
    }
  }
}

TEST(DropletComponents, ShedBeadsAndSmallTrailsAreNoDaughters) {
  std::mt19937_64 rng(5);
  Cloud c;
  slab(c, 0.0, 0.02, 0.0, 0.01, rng);
  const int main_beads = static_cast<int>(c.ids.size());
  // A trail of 30 beads in a line, 5 mm below, and 40 lone beads: each under 10 %.
  for (int i = 0; i < 30; ++i) c.add(0.01, -0.005 - i * 1.0e-3, 0.005, 0.55e-3);
  for (int i = 0; i < 40; ++i) c.add(0.03 + 0.004 * i, 0.02, 0.005, 0.55e-3);
  const auto dc = droplet_components(c.xyz, c.radius, c.ids);
  EXPECT_EQ(dc.daughters, 1);
  EXPECT_NEAR(dc.largest, static_cast<double>(main_beads) / c.ids.size(), 1e-12);
  EXPECT_GT(dc.second, 0);
  // The numbering follows size: the slab is component 0 and the trail component 1.
  EXPECT_EQ(dc.label[0], 0);
  EXPECT_EQ(dc.label[static_cast<std::size_t>(main_beads)], 1);
}

TEST(DropletComponents, DoNotDependOnIdOrderOrPosition) {
  std::mt19937_64 rng(3);
  Cloud c;
  slab(c, 0.0, 0.008, 0.0, 0.004, rng);
  slab(c, 0.0105, 0.016, 0.0, 0.004, rng);
  const auto a = droplet_components(c.xyz, c.radius, c.ids);
  std::vector<std::int32_t> shuffled = c.ids;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  Cloud moved = c;
  for (std::size_t i = 0; i < moved.xyz.size(); i += 3)
    moved.xyz[i] += 0.1234567, moved.xyz[i + 1] -= 0.05;
  const auto b = droplet_components(c.xyz, c.radius, shuffled);
  const auto m = droplet_components(moved.xyz, moved.radius, moved.ids);
  EXPECT_EQ(a.daughters, 2);
  EXPECT_EQ(b.daughters, a.daughters);
  EXPECT_EQ(m.daughters, a.daughters);
  EXPECT_DOUBLE_EQ(b.largest, a.largest);
  EXPECT_DOUBLE_EQ(m.second, a.second);
}

TEST(DetachmentTime, NeedsTheSplitToPersist) {
  std::vector<double> t;
  for (int k = 0; k < 100; ++k) t.push_back(0.02 * k);
  // Flickers of one frame in three (a bead bridge opening each cycle) are not a detachment.
  std::vector<int> flicker(100, 1);
  for (int k = 10; k < 100; k += 3) flicker[static_cast<std::size_t>(k)] = 2;
  EXPECT_TRUE(std::isnan(detachment_time(t, flicker, 0.2)));
  // A lasting split from frame 60 (1.2 s), after one brief one at 0.4 s.
  std::vector<int> lasting(100, 1);
  lasting[20] = 2;
  for (int k = 60; k < 100; ++k) lasting[static_cast<std::size_t>(k)] = 2;
  EXPECT_DOUBLE_EQ(detachment_time(t, lasting, 0.2), t[60]);
  // Too close to the end of the record to be confirmed.
  std::vector<int> late(100, 1);
  for (int k = 95; k < 100; ++k) late[static_cast<std::size_t>(k)] = 2;
  EXPECT_TRUE(std::isnan(detachment_time(t, late, 0.2)));
  EXPECT_TRUE(std::isnan(detachment_time({}, {}, 0.2)));
}

// Films a fake run (no exposure blur) and reads back its truth.
TruthReader render_truth(const gd::sim::test::FakeRun& r, const gd::test::TempDir& dir) {
  gd::sim::test::write_run(dir / "run.h5", r);
  ClipOptions o;
  o.output = dir / "clip.avi";
  o.truth = dir / "truth.h5";
  o.camera.exposure_s = 0;
  o.quiet = true;
  render_run(dir / "run.h5", o);
  return TruthReader(o.truth);
}

// End to end through `sim render --truth`: a droplet of two halves that part at 0.1 mm per frame
// from frame 10 on. The truth's detachment is the first frame whose gap exceeds the joining
// distance (0.275 mm: frame 13, from jitter-free halves), every frame before it one daughter.
TEST(SplitTruth, TheRenderTruthTimesTheDetachmentOfTwoPartingHalves) {
  gd::sim::test::FakeRun r;
  r.width = 0.06;
  r.height = 0.04;
  std::mt19937_64 rng(1);
  Cloud left, right;
  const double d = 1.1e-3;
  for (double z = d / 2; z < 0.01; z += d)
    for (double y = 0.015; y < 0.021; y += d)
      for (double x = 0.019; x < 0.0295; x += d) {
        left.add(x, y, z, d / 2);
        right.add(x + 10 * d, y, z, d / 2);
      }
  const std::size_t n = left.radius.size();
  for (std::size_t i = 0; i < 2 * n; ++i) r.radius.push_back(d / 2), r.type.push_back(1);
  const int frames = 40;
  for (int k = 0; k < frames; ++k) {
    r.times.push_back(0.02 * k);
    const double shift = k > 10 ? 0.5e-4 * (k - 10) : 0.0;  // each half: gap grows 0.1 mm a frame
    std::vector<double> x;
    for (std::size_t i = 0; i < n; ++i)
      x.insert(x.end(), {left.xyz[3 * i] - shift, left.xyz[3 * i + 1], left.xyz[3 * i + 2]});
    for (std::size_t i = 0; i < n; ++i)
      x.insert(x.end(), {right.xyz[3 * i] + shift, right.xyz[3 * i + 1], right.xyz[3 * i + 2]});
    r.x.push_back(x);
  }
  gd::test::TempDir dir;
  const TruthReader t = render_truth(r, dir);
  const auto dau = t.daughters();
  ASSERT_EQ(static_cast<long>(dau.size()), t.frames());
  // Gap at frame k > 10: 0.1 mm × (k − 10); above 0.275 mm from k = 13.
  for (long k = 0; k < t.frames(); ++k)
    EXPECT_EQ(dau[static_cast<std::size_t>(k)], k >= 13 ? 2 : 1) << "frame " << k;
  EXPECT_NEAR(t.detachment_time(), t.time(13), 1e-9);
  // The camera sees the whole droplet here (it is no thicker than the bed), so the beads it sees
  // part at the same frame.
  EXPECT_NEAR(t.detachment_time_seen(), t.time(13), 1e-9);
}

// The front layer parts while a slab of droplet beads behind it, deeper than the camera sees
// (FrameRenderer's layer depth, 1.7 mm), keeps holding both halves: the picture splits at frame
// 13, the droplet never does. The truth tells the two apart.
TEST(SplitTruth, TheFrontLayerCanPartWhileTheBeadsBehindItHold) {
  gd::sim::test::FakeRun r;
  r.width = 0.06;
  r.height = 0.04;
  const double d = 1.1e-3;
  Cloud front, back;
  for (double y = 0.015; y < 0.021; y += d)
    for (double x = 0.019; x < 0.0295; x += d) {
      front.add(x, y, d / 2, d / 2);
      front.add(x + 10 * d, y, d / 2, d / 2);
    }
  // The slab: centres from 1.8 mm deep (unseen), within the joining gap of the front beads.
  for (double z = 1.8e-3; z < 0.0095; z += d)
    for (double y = 0.015; y < 0.021; y += d)
      for (double x = 0.017; x < 0.043; x += d) back.add(x, y, z, d / 2);
  const std::size_t nf = front.radius.size(), nb = back.radius.size();
  for (std::size_t i = 0; i < nf + nb; ++i) r.radius.push_back(d / 2), r.type.push_back(1);
  const int frames = 30;
  for (int k = 0; k < frames; ++k) {
    r.times.push_back(0.02 * k);
    const double shift = k > 10 ? 0.5e-4 * (k - 10) : 0.0;
    std::vector<double> x;
    for (std::size_t i = 0; i < nf; ++i) {
      const double sx = front.xyz[3 * i] < 0.0295 ? -shift : shift;  // left half left
      x.insert(x.end(), {front.xyz[3 * i] + sx, front.xyz[3 * i + 1], front.xyz[3 * i + 2]});
    }
    x.insert(x.end(), back.xyz.begin(), back.xyz.end());
    r.x.push_back(x);
  }
  gd::test::TempDir dir;
  const TruthReader t = render_truth(r, dir);
  const auto all = t.daughters(), seen = t.daughters_seen();
  ASSERT_EQ(static_cast<long>(seen.size()), t.frames());
  for (long k = 0; k < t.frames(); ++k) {
    EXPECT_EQ(all[static_cast<std::size_t>(k)], 1) << "frame " << k;
    EXPECT_EQ(seen[static_cast<std::size_t>(k)], k >= 13 ? 2 : 1) << "frame " << k;
  }
  EXPECT_TRUE(std::isnan(t.detachment_time()));
  EXPECT_NEAR(t.detachment_time_seen(), t.time(13), 1e-9);
}

}  // namespace
}  // namespace gd::sim::render
