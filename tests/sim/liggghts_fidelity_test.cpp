// Issue 9's simulator fidelity fixes, found side by side with LIGGGHTS 3.8: a frozen partner
// is immovable (m* = m_other), contact.history_reset = "separation" | "rebuild", and setup()
// leaves the stored histories as they are (docs/contact-history.md).
#include <cmath>

#include <gtest/gtest.h>

#include "sim/coupled/simulation.hpp"
#include "tests/sim/dem_fixtures.hpp"

namespace gd::sim {
namespace {

using test::bulk_type;
using test::droplet_type;

// Sphere 0 (type ta) moves at v along x into sphere 1 (type tb), which is frozen as during
// packing preparation. Returns the effective restitution −v_out/v_in.
double bounce_off_frozen(const ParticleType& ta, ParticleType tb, double v) {
  tb.name = "frozen";
  const Materials m = test::materials({ta, tb});
  System s;
  const double ra = 0.5 * ta.diameter, rb = 0.5 * tb.diameter;
  s.add({0.01, 0.01, 0.01}, ra, ta.density, 0);
  s.add({0.01 + ra + rb + 0.02e-3, 0.01, 0.01}, rb, tb.density, 1);
  s.v[0] = {v, 0, 0};
  s.freeze(1);
  Simulation sim(std::move(s), m, WallSet{}, test::no_gravity());
  bool touched = false;
  for (long k = 0; k < 1'000'000; ++k) {
    sim.step();
    const System& q = sim.system();
    const double gap = norm(q.x[1] - q.x[0]) - (ra + rb);
    if (gap < 0) touched = true;
    if (touched && gap > 0) {
      const std::size_t a = q.id[0] == 0 ? 0 : 1;
      EXPECT_EQ(norm(q.v[1 - a]), 0.0) << "the frozen sphere moved";
      return -q.v[a].x / v;
    }
  }
  ADD_FAILURE() << "the spheres never separated";
  return 0;
}

TEST(LiggghtsFidelity, AFrozenPartnerIsImmovableSoRestitutionIsTheInput) {
  for (const double e : {0.5, 0.7, 0.88}) {
    for (const double v : {0.02, 0.1, 0.5}) {
      ParticleType t = bulk_type();
      t.restitution = e;
      // Same type, and a lighter droplet particle against frozen bulk (mixing takes min e).
      EXPECT_NEAR(bounce_off_frozen(t, t, v), e, 0.01 * e) << "e = " << e << ", v = " << v;
      ParticleType d = droplet_type();
      d.restitution = e;
      EXPECT_NEAR(bounce_off_frozen(d, t, v), e, 0.01 * e) << "droplet, e = " << e;
    }
  }
}

// Two bulk spheres pressed together while one slides past the other builds a tangential
// history; the spheres are then pulled apart by less than the skin (no rebuild).
struct SlidingPair {
  Simulation sim;
  double contact_x;
};

SlidingPair sliding_pair(HistoryReset mode) {
  const ParticleType t = bulk_type();
  const double r = 0.5 * t.diameter;
  System s;
  s.add({0.01, 0.01, 0.01}, r, t.density, 0);
  s.add({0.01 + 2 * r - 2e-6, 0.01, 0.01}, r, t.density, 0);  // 2 µm overlap
  s.freeze(0);
  s.v[1] = {0, 0.002, 0};
  DemSettings d = test::no_gravity();
  d.history_reset = mode;
  SlidingPair p{Simulation(std::move(s), test::materials({t}), WallSet{}, d), 0.01 + 2 * r};
  for (int k = 0; k < 20; ++k) p.sim.step();
  return p;
}

Vec3 only_history(const Simulation& sim) {
  EXPECT_EQ(sim.neighbors().history.size(), 1u);
  return sim.neighbors().history.empty() ? Vec3{} : sim.neighbors().history[0];
}

void move_partner(Simulation& sim, double x) {
  System& s = sim.system();
  const std::size_t b = s.id[0] == 1 ? 0 : 1;
  s.x[b].x = x;
  s.v[b] = {};
}

TEST(LiggghtsFidelity, HistoryResetSeparationForgetsAtOnce) {
  SlidingPair p = sliding_pair(HistoryReset::Separation);
  ASSERT_GT(norm(only_history(p.sim)), 0.0);
  const long builds = p.sim.neighbors().builds;
  const double xi = norm(only_history(p.sim));
  move_partner(p.sim, p.contact_x + 5e-6);  // 5 µm apart
  p.sim.step();
  EXPECT_EQ(p.sim.neighbors().builds, builds);
  EXPECT_EQ(norm(only_history(p.sim)), 0.0);
  // A re-contact starts afresh: only what one step adds.
  move_partner(p.sim, p.contact_x - 2e-6);
  p.sim.step();
  EXPECT_LT(norm(only_history(p.sim)), 0.2 * xi);
}

TEST(LiggghtsFidelity, HistoryResetRebuildKeepsItUntilTheNextRebuild) {
  SlidingPair p = sliding_pair(HistoryReset::Rebuild);
  const Vec3 xi = only_history(p.sim);
  ASSERT_GT(norm(xi), 0.0);
  const long builds = p.sim.neighbors().builds;
  move_partner(p.sim, p.contact_x + 5e-6);
  for (int k = 0; k < 3; ++k) p.sim.step();
  ASSERT_EQ(p.sim.neighbors().builds, builds);
  EXPECT_EQ(only_history(p.sim), xi) << "kept while apart";
  // Re-contact before a rebuild starts from the old value (less what one step's spin adds).
  move_partner(p.sim, p.contact_x - 2e-6);
  p.sim.step();
  EXPECT_GT(norm(only_history(p.sim)), 0.8 * norm(xi));
  // Apart again, then far enough to rebuild the list: the history is gone.
  move_partner(p.sim, p.contact_x + 5e-6);
  p.sim.step();
  EXPECT_GT(norm(only_history(p.sim)), 0.0);
  move_partner(p.sim, p.contact_x + 0.3e-3);  // more than half the skin
  p.sim.step();
  EXPECT_GT(p.sim.neighbors().builds, builds);
  for (const Vec3& h : p.sim.neighbors().history) EXPECT_EQ(norm(h), 0.0);
  EXPECT_TRUE(p.sim.history().empty());
}

TEST(LiggghtsFidelity, SetupLeavesTheStoredHistoryAsItIs) {
  const ParticleType t = bulk_type();
  const double r = 0.5 * t.diameter;
  for (const double size : {1e-7, 1e-5, 1e-3}) {  // below and far above the Coulomb cap
    System s;
    s.add({0.01, 0.01, 0.01}, r, t.density, 0);
    s.add({0.01 + 2 * r - 1e-6, 0.01, 0.01}, r, t.density, 0);
    ContactHistory h;
    h.a = {1};
    h.b = {0};
    // A normal component (along x) too: a step would project it away.
    const Vec3 xi{0.5 * size, size, -0.25 * size};
    h.xi = {xi};
    Simulation sim(std::move(s), test::materials({t}), WallSet{}, test::no_gravity(), nullptr, h);
    sim.setup();
    ASSERT_EQ(sim.neighbors().history.size(), 1u);
    const System& q = sim.system();
    const Vec3 stored = sim.neighbors().history[0];
    // Oriented for the slot's owner: ±ξ.
    const Vec3 expect = q.id[0] == 1 ? xi : Vec3{-xi.x, -xi.y, -xi.z};
    EXPECT_EQ(stored, expect) << "size " << size;
    sim.step();
    // The first step does project it onto the tangent plane (n along x).
    EXPECT_NEAR(sim.neighbors().history[0].x, 0.0, 1e-12 + 1e-9 * size) << "size " << size;
  }
}

}  // namespace
}  // namespace gd::sim
