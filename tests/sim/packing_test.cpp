// Packing preparation (II.B.2) on a small bed, and its HDF5 cache.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "sim/scene/packing.hpp"
#include "tests/support/test_support.hpp"

namespace gd::sim {
namespace {

namespace fs = std::filesystem;

// A bed 12 mm wide, 4 mm thick, 12 mm deep; a 4 mm droplet whose bottom edge is 5 mm below the
// surface (the paper's procedure at a size a test can afford).
Scenario small_bed(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets{"box.width=0.012",
                                "box.height=0.03",
                                "box.thickness=0.004",
                                "packing.height=0.012",
                                "droplet.size=0.004",
                                "droplet.depth=0.005",
                                "packing.max_settle_time=1.0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return parse_scenario("", "small.toml", sets);
}

TEST(Packing, PouredCutFilledAndToppedUpFlat) {
  gd::test::TempDir tmp;
  const Scenario sc = small_bed();
  const Packing p = prepare_packing(sc, {tmp / "cache", true});
  const System& s = p.particles;
  const double H = sc.packing.height, rb = 0.85e-3;
  const double x0 = sc.droplet.center_x - 0.5 * sc.droplet.size;
  const double x1 = sc.droplet.center_x + 0.5 * sc.droplet.size;
  const double y0 = H - sc.droplet.depth, y1 = y0 + sc.droplet.size;
  ASSERT_GT(s.size(), 100u);
  // Flat surface at the bed height.
  EXPECT_LE(p.surface, H + 1e-12);
  EXPECT_GT(p.surface, H - 2 * rb);
  long droplet = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.id[i], static_cast<std::int32_t>(i));
    const Vec3 q = s.x[i];
    const double r = s.radius[i];
    // Inside the box (walls may be indented by a few micrometres).
    EXPECT_GT(q.x, r - 2e-5);
    EXPECT_LT(q.x, sc.box.width - r + 2e-5);
    EXPECT_GT(q.z, r - 2e-5);
    EXPECT_LT(q.z, sc.box.thickness - r + 2e-5);
    EXPECT_GT(q.y, r - 2e-5);
    EXPECT_EQ(s.v[i], Vec3{});
    if (s.type[i] == 1) {
      ++droplet;
      // In the cuboid. Poured between retaining walls, the droplet particles touch the walls
      // (centres ≥ R_d inside); released, the boundary relaxes into the neighbouring bulk's
      // pores by less than a bulk diameter.
      EXPECT_GE(q.x, x0 - 2 * rb) << i;
      EXPECT_LE(q.x, x1 + 2 * rb) << i;
      EXPECT_GE(q.y, y0 - 2 * rb) << i;
      EXPECT_LE(q.y + r, y1 + 1e-12) << i;
    } else {
      // No bulk particle inside the cuboid.
      const bool inside = q.x > x0 + rb && q.x < x1 - rb && q.y > y0 + rb && q.y < y1 - rb;
      EXPECT_FALSE(inside) << "bulk particle " << i << " at " << q.x << ", " << q.y;
    }
  }
  // Roughly filled: a random packing of 1.1 mm spheres in a 4 × 4 × 4 mm cuboid holds ~50.
  EXPECT_GT(droplet, 25);
  // Overlaps of a settled, soft (E = 5 MPa) packing stay small.
  double worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double d = norm(s.x[i] - s.x[j]);
      worst = std::max(worst, (s.radius[i] + s.radius[j] - d) / std::min(s.radius[i], s.radius[j]));
    }
  EXPECT_LT(worst, 0.02);
  EXPECT_FALSE(p.history.empty());  // the resting contacts keep their friction

  // The second time it comes from the cache, bit for bit.
  const Packing again = prepare_packing(sc, {tmp / "cache", true});
  EXPECT_TRUE(again.from_cache);
  EXPECT_TRUE(again.particles.x == s.x);
  EXPECT_EQ(again.particles.type, s.type);
  EXPECT_EQ(again.history.a, p.history.a);
  EXPECT_EQ(gd::test::list_files(tmp / "cache").size(), 1u);
  // Another parameter, another packing.
  EXPECT_NE(packing_cache_file(small_bed({"run.seed=2"}), tmp / "cache"),
            packing_cache_file(sc, tmp / "cache"));
  EXPECT_NE(packing_key(small_bed({"droplet.depth=0.006"})), packing_key(sc));
  // Output-only parameters do not change the packing.
  EXPECT_EQ(packing_key(small_bed({"run.duration=3", "vibration.amplitude=0.002"})),
            packing_key(sc));
}

TEST(Packing, BedWithoutDropletAndOtherSizes) {
  gd::test::TempDir tmp;
  const Scenario sc =
      small_bed({"droplet.enabled=false", "box.width=0.008", "packing.height=0.008"});
  const Packing p = prepare_packing(sc, {"", true});
  EXPECT_GT(p.particles.size(), 30u);
  EXPECT_LE(p.surface, 0.008 + 1e-12);
  EXPECT_GT(p.surface, 0.008 - 1.7e-3);
  for (auto t : p.particles.type) EXPECT_EQ(t, 0);
}

}  // namespace
}  // namespace gd::sim
