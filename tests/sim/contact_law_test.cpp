// The Hertz–Mindlin law of docs/architecture.md against theory: restitution, contact time, Coulomb.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/coupled/simulation.hpp"
#include "tests/sim/dem_fixtures.hpp"

namespace gd::sim {
namespace {

using test::bulk_type;
using test::droplet_type;

struct Collision {
  double restitution = 0;
  double contact_time = 0;  // from the interpolated first and last touching instants [s]
};

// Two spheres approaching head-on at relative speed v along x (no gravity, no walls).
Collision head_on(ParticleType ta, ParticleType tb, double v, double dt, bool same_type) {
  std::vector<ParticleType> types{ta};
  if (!same_type) types.push_back(tb);
  const Materials m = test::materials(types);
  System s;
  const double ra = 0.5 * ta.diameter, rb = 0.5 * tb.diameter;
  const double gap = 0.02e-3;
  s.add({0.01, 0.01, 0.01}, ra, ta.density, 0);
  s.add({0.01 + ra + rb + gap, 0.01, 0.01}, rb, tb.density, same_type ? 0 : 1);
  const double ma = s.mass[0], mb = s.mass[1];
  // Zero total momentum: v_a = v mb/(ma+mb), v_b = −v ma/(ma+mb).
  s.v[0] = {v * mb / (ma + mb), 0, 0};
  s.v[1] = {-v * ma / (ma + mb), 0, 0};
  Simulation sim(std::move(s), m, WallSet{}, test::no_gravity(dt));
  const auto gap_of = [&] {
    const System& q = sim.system();
    return norm(q.x[1] - q.x[0]) - (ra + rb);
  };
  double prev_gap = gap_of(), t_in = -1, t_out = -1;
  for (long k = 0; k < 10'000'000 && t_out < 0; ++k) {
    sim.step();
    const double g = gap_of();
    const double t = sim.time();
    if (t_in < 0 && g < 0) t_in = t - dt * g / (g - prev_gap);
    if (t_in >= 0 && g >= 0) t_out = t - dt * g / (g - prev_gap);
    prev_gap = g;
  }
  EXPECT_GT(t_out, 0) << "the spheres never separated";
  const System& q = sim.system();
  // ids tell the spheres apart even if the neighbor search re-sorted them.
  const Vec3 va = q.id[0] == 0 ? q.v[0] : q.v[1];
  const Vec3 vb = q.id[0] == 0 ? q.v[1] : q.v[0];
  return {-(va.x - vb.x) / v, t_out - t_in};
}

class Restitution : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(Restitution, EffectiveEqualsInputWithinOnePercent) {
  const auto [e, v] = GetParam();
  ParticleType t = bulk_type();
  t.restitution = e;
  const Collision c = head_on(t, t, v, 1e-5, true);
  EXPECT_NEAR(c.restitution, e, 0.01 * e) << "v = " << v << " m/s";
}

INSTANTIATE_TEST_SUITE_P(TableOne, Restitution,
                         ::testing::Combine(::testing::Values(0.7, 0.88),
                                            ::testing::Values(0.01, 0.03, 0.1, 0.3, 1.0)));

TEST(Restitution, MixedPairTakesTheLowerRestitution) {
  const Collision c = head_on(bulk_type(), droplet_type(), 0.2, 1e-5, false);
  EXPECT_NEAR(c.restitution, 0.7, 0.007);
}

TEST(ContactTime, MatchesHertzTheoryAsRestitutionGoesToOne) {
  ParticleType t = bulk_type();
  t.restitution = 0.9999;
  for (double v : {0.01, 0.1, 1.0}) {
    const Collision c = head_on(t, t, v, 1e-5, true);
    const PairCoefficients pc = pair_coefficients(t, t, t.restitution, t.friction);
    const double m = t.density * 4.0 / 3.0 * M_PI * std::pow(0.5 * t.diameter, 3);
    const double tc = hertz_contact_time(0.5 * m, 0.25 * t.diameter, pc.e_star, v);
    EXPECT_NEAR(c.contact_time, tc, 0.03 * tc) << "v = " << v;
    EXPECT_NEAR(c.restitution, t.restitution, 1e-3);
  }
}

}  // namespace
}  // namespace gd::sim
