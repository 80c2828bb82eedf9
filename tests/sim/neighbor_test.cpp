// The Verlet list: complete against brute force, cell-sorted, and tangential histories that
// survive rebuilds and re-sorting (keyed by particle id).
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "sim/coupled/simulation.hpp"
#include "sim/dem/cell_verlet_search.hpp"
#include "sim/dem/contact_traversal.hpp"
#include "sim/scene/lattice.hpp"
#include "tests/sim/dem_fixtures.hpp"

namespace gd::sim {
namespace {

using test::bulk_type;

System random_particles(int n, std::uint64_t seed) {
  Random rng(seed);
  System s;
  for (int i = 0; i < n; ++i) {
    const double r = rng.uniform(0.4e-3, 0.9e-3);
    s.add({rng.uniform(0, 0.02), rng.uniform(0, 0.03), rng.uniform(0, 0.006)}, r, 2500, 0);
  }
  return s;
}

TEST(Neighbors, HalfListHoldsExactlyThePairsWithinTheSkin) {
  System s = random_particles(1500, 11);
  const double skin = 0.3e-3;
  const WallSet walls = WallSet::box({0.02, 0.03, 0.006}, true);
  NeighborList nl;
  CellVerletSearch(skin).build(s, walls, {}, nl, 2);
  std::set<std::pair<int, int>> listed;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const int j = nl.partner[static_cast<std::size_t>(k)];
      EXPECT_GT(j, static_cast<int>(i));  // half list, owner first
      EXPECT_TRUE(listed.insert({s.id[i], s.id[static_cast<std::size_t>(j)]}).second);
    }
  std::size_t expected = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double cut = s.radius[i] + s.radius[j] + skin;
      if (norm2(s.x[i] - s.x[j]) >= cut * cut) continue;
      ++expected;
      const auto key = std::minmax(s.id[i], s.id[j]);
      EXPECT_TRUE(listed.count({key.first, key.second}) + listed.count({key.second, key.first}))
          << "pair " << s.id[i] << "-" << s.id[j] << " missing";
    }
  EXPECT_EQ(listed.size(), expected);
  // Wall candidates: every particle within R + skin of a wall.
  for (std::size_t i = 0; i < s.size(); ++i) {
    int near = 0;
    for (std::size_t w = 0; w < walls.size(); ++w)
      near += walls[w].distance(s.x[i]) < s.radius[i] + skin;
    EXPECT_EQ(nl.wall_offset[i + 1] - nl.wall_offset[i], near);
  }
  // Sorted by cell, the vertical axis slowest: the cell rows ascend through the arrays.
  double r_max = 0, y_min = s.x[0].y;
  for (std::size_t i = 0; i < s.size(); ++i) {
    r_max = std::max(r_max, s.radius[i]);
    y_min = std::min(y_min, s.x[i].y);
  }
  const auto row = [&](std::size_t i) {
    return static_cast<long>((s.x[i].y - y_min) / (2 * r_max + skin));
  };
  for (std::size_t i = 1; i < s.size(); ++i) EXPECT_LE(row(i - 1), row(i)) << i;
  // Ids stay a permutation.
  std::vector<std::int32_t> ids = s.id;
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], static_cast<std::int32_t>(i));
}

TEST(Neighbors, RebuildsWhenAParticleMovedHalfTheSkin) {
  System s = random_particles(50, 2);
  CellVerletSearch search(0.2e-3);
  NeighborList nl;
  EXPECT_TRUE(search.needs_rebuild(s, nl, 1));
  search.build(s, {}, {}, nl);
  EXPECT_FALSE(search.needs_rebuild(s, nl, 1));
  s.x[7].x += 0.099e-3;
  EXPECT_FALSE(search.needs_rebuild(s, nl, 1));
  s.x[7].x += 0.002e-3;
  EXPECT_TRUE(search.needs_rebuild(s, nl, 1));
}

// Two spheres in sticking contact, sheared; the list rebuilt with the pair's owner swapped
// (the order reversed) carries ξ over as −ξ, and the next forces are bit-identical.
TEST(Neighbors, TangentialHistorySurvivesRebuildAndReordering) {
  const ParticleType t = bulk_type();
  const Materials m = test::materials({t});
  const double r = 0.5 * t.diameter;
  System s;
  s.add({0.01, 0.01, 0.003}, r, t.density, 0);
  s.add({0.01 + 2 * r - 0.01e-3, 0.01, 0.003}, r, t.density, 0);
  s.v[1] = {0, 0.002, 0};  // shear
  HertzMindlinHistory law;
  CellVerletSearch search(0.3e-3);
  NeighborList nl;
  search.build(s, {}, {}, nl);
  for (int k = 0; k < 20; ++k) {
    s.x[1].y += 0.002 * 1e-5;
    law.compute(s, nl, {}, m, 1e-5, nullptr);
  }
  const ContactHistory before = nl.export_history(s);
  ASSERT_EQ(before.pair_count(), 1u);
  EXPECT_GT(norm(before.xi[0]), 0);

  // Reference: one more step on the old list.
  System a = s;
  NeighborList nla = nl;
  law.compute(a, nla, {}, m, 1e-5, nullptr);

  // Same state, particles in the opposite order, list rebuilt from the id-keyed history stored
  // from the other side (b, a, −ξ), as a rank holding the pair the other way round would.
  System b = s;
  b.permute({1, 0});
  ContactHistory flipped = before;
  std::swap(flipped.a, flipped.b);
  flipped.xi[0] = -flipped.xi[0];
  NeighborList nlb;
  search.build(b, {}, flipped, nlb);
  ASSERT_EQ(nlb.pair_count(), 1u);
  // Both in one cell: sorted by id whatever the previous order (the canonical order).
  ASSERT_EQ(before.a[0], 0);
  ASSERT_EQ(b.id[0], 0);
  ASSERT_EQ(flipped.a[0], 1);
  law.compute(b, nlb, {}, m, 1e-5, nullptr);
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 0; j < 2; ++j)
      if (a.id[i] == b.id[j]) {
        EXPECT_TRUE(a.f[i] == b.f[j]) << "force on particle " << a.id[i];
        EXPECT_TRUE(a.torque[i] == b.torque[j]);
      }
  // And through the public loop: a sheared pair keeps its spring across a forced re-sort.
  const ContactHistory after = nlb.export_history(b);
  ASSERT_EQ(after.pair_count(), 1u);
  const ContactHistory ref = nla.export_history(a);
  const Vec3 xa = ref.a[0] == after.a[0] ? ref.xi[0] : -ref.xi[0];
  EXPECT_TRUE(xa == after.xi[0]);
}

}  // namespace
}  // namespace gd::sim
