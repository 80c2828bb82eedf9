// The laws composed over the shared traversal (issue 22 item 1): LIGGGHTS' `hooke` normal model
// against the linear spring-dashpot's theory, its stiffness against Hertz at the characteristic
// velocity, and the `no_history` tangential model's viscous friction with its Coulomb cap.
// Classes of cases: both TABLE I types and their mixed pair, walls, several e and speeds.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/coupled/simulation.hpp"
#include "sim/dem/cell_verlet_search.hpp"
#include "sim/dem/contact_traversal.hpp"
#include "tests/sim/dem_fixtures.hpp"

namespace gd::sim {
namespace {

using test::bulk_type;
using test::droplet_type;

DemSettings hooke(double v_char, std::string tangential = "history") {
  DemSettings d = test::no_gravity(1e-6);
  d.contact_model = "hooke";
  d.tangential_model = std::move(tangential);
  d.law.characteristic_velocity = v_char;
  return d;
}

struct Impact {
  double restitution = 0;
  double contact_time = 0;  // first to last touching instant, interpolated [s]
  double max_overlap = 0;   // [m]
  double m_star = 0, r_star = 0;
};

// Sphere a (type ta) moving at v into sphere b (type tb) at rest, or into a wall when tb is
// null; zero total momentum for pairs.
Impact impact(const ParticleType& ta, const ParticleType* tb, double v, const DemSettings& d) {
  std::vector<ParticleType> types{ta};
  if (tb) types.push_back(*tb);
  const Materials m = test::materials(types);
  System s;
  const double ra = 0.5 * ta.diameter, gap = 0.01e-3;
  WallSet walls;
  Impact out;
  if (tb) {
    const double rb = 0.5 * tb->diameter;
    s.add({0.01, 0.01, 0.01}, ra, ta.density, 0);
    s.add({0.01 + ra + rb + gap, 0.01, 0.01}, rb, tb->density, 1);
    const double ma = s.mass[0], mb = s.mass[1];
    s.v[0] = {v * mb / (ma + mb), 0, 0};
    s.v[1] = {-v * ma / (ma + mb), 0, 0};
    out.m_star = ma * mb / (ma + mb);
    out.r_star = ra * rb / (ra + rb);
  } else {
    walls.add({{-1, 0, 0}, -0.02, "wall"});  // the plane x = 0.02, normal towards −x
    s.add({0.02 - ra - gap, 0.01, 0.01}, ra, ta.density, 0);
    s.v[0] = {v, 0, 0};
    out.m_star = s.mass[0];
    out.r_star = ra;
  }
  Simulation sim(std::move(s), m, walls, d);
  const auto gap_of = [&] {
    const System& q = sim.system();
    return tb ? norm(q.x[1] - q.x[0]) - (q.radius[0] + q.radius[1]) : 0.02 - q.x[0].x - ra;
  };
  double prev = gap_of(), t_in = -1, t_out = -1;
  for (long k = 0; k < 20'000'000 && t_out < 0; ++k) {
    sim.step();
    const double g = gap_of(), t = sim.time();
    if (t_in < 0 && g < 0) t_in = t - d.dt * g / (g - prev);
    if (t_in >= 0 && g >= 0) t_out = t - d.dt * g / (g - prev);
    out.max_overlap = std::max(out.max_overlap, -g);
    prev = g;
  }
  EXPECT_GT(t_out, 0) << "never separated";
  const System& q = sim.system();
  if (tb) {
    const Vec3 va = q.id[0] == 0 ? q.v[0] : q.v[1];
    const Vec3 vb = q.id[0] == 0 ? q.v[1] : q.v[0];
    out.restitution = -(va.x - vb.x) / v;
  } else {
    out.restitution = -q.v[0].x / v;
  }
  out.contact_time = t_out - t_in;
  return out;
}

// A linear spring-dashpot restitutes exactly e at every speed (no force limiting: the dashpot's
// pull at the end is part of the mapping), and lasts π/ω_d with ω_d² = k_n/m* − (γ_n/2m*)²;
// the integrator adds a first-order error in dt.
TEST(Hooke, RestitutionIsTheInputAtEverySpeedForPairsAndWalls) {
  const ParticleType bulk = bulk_type(), drop = droplet_type();
  for (const double e : {0.3, 0.7, 0.95}) {
    for (const double v : {0.02, 0.2, 1.0}) {
      ParticleType a = bulk, b = drop;
      a.restitution = b.restitution = e;
      for (int kind = 0; kind < 3; ++kind) {
        const ParticleType* other = kind == 0 ? &a : kind == 1 ? &b : nullptr;
        const Impact c = impact(kind == 1 ? b : a, kind == 1 ? &a : other, v, hooke(0.3));
        const std::string what = std::string(kind == 0   ? "bulk-bulk"
                                             : kind == 1 ? "droplet-bulk"
                                                         : "bulk-wall") +
                                 ", e = " + std::to_string(e) + ", v = " + std::to_string(v);
        // The partner (sphere or wall) is always of the bulk type.
        const PairCoefficients p = pair_coefficients(kind == 1 ? b : a, a, e, 0.5);
        const NormalHooke::Coefficients h = NormalHooke::coefficients(p, {0.3, true});
        const double kn = NormalHooke::stiffness(h, c.r_star, c.m_star);
        const double gn = std::sqrt(4 * c.m_star * kn / h.damping_denominator);
        const double wd = std::sqrt(kn / c.m_star - std::pow(gn / (2 * c.m_star), 2));
        EXPECT_NEAR(c.contact_time, std::numbers::pi / wd, 2e-3 * std::numbers::pi / wd) << what;
        // Velocity Verlet feeds the dashpot a velocity half a step old: a first-order loss of
        // about e γ_n dt/m* (0.24 % of e at e = 0.3, where γ_n dt/m* = 0.7 %), bounded here by
        // twice that.
        EXPECT_NEAR(c.restitution, e, 1e-4 + 2 * e * gn * hooke(0.3).dt / c.m_star) << what;
      }
    }
  }
}

// k_n is the stiffness whose elastic peak overlap at the characteristic velocity V is Hertz's:
// δ_max = (15 m* V² / (16 E* √R*))^(2/5); at other speeds it scales as v (Hertz: v^(4/5)).
TEST(Hooke, PeakOverlapAtTheCharacteristicVelocityIsHertzs) {
  for (const ParticleType& base : {bulk_type(), droplet_type()}) {
    ParticleType t = base;
    t.restitution = 1.0;
    for (const double v_char : {0.05, 0.5}) {
      const Impact c = impact(t, &t, v_char, hooke(v_char));
      const double e_star = test::materials({t}).pair(0, 0).e_star;
      const double hertz =
          std::pow(15 * c.m_star * v_char * v_char / (16 * e_star * std::sqrt(c.r_star)), 0.4);
      EXPECT_NEAR(c.max_overlap, hertz, 1e-3 * hertz) << t.name << ", V = " << v_char;
      const Impact slow = impact(t, &t, 0.5 * v_char, hooke(v_char));
      EXPECT_NEAR(slow.max_overlap, 0.5 * c.max_overlap, 1e-3 * c.max_overlap) << t.name;
      EXPECT_NEAR(c.restitution, 1.0, 1e-4);
    }
  }
}

// no_history: F_t = −min(μ|F_n|, γ_t|v_t|) v_t/|v_t| for a sphere held at a fixed overlap on
// the floor and dragged along x without rotating; nothing is stored per contact.
TEST(NoHistory, ViscousFrictionUpToTheCoulombCapAndNoHistoryKept) {
  for (const bool hertz : {true, false}) {
    const ParticleType t = bulk_type();
    const Materials m = test::materials({t});
    WallSet walls;
    walls.add({{0, 1, 0}, 0.0, "floor"});
    const double r = 0.5 * t.diameter, overlap = 0.02e-3;
    const LawParameters q{0.3, true};
    const PairCoefficients& p = m.pair(0, 0);
    for (const double u : {1e-4, 1e-3, 1e-2, 1e-1, 1.0}) {
      System s;
      s.add({0.01, r - overlap, 0.01}, r, t.density, 0);
      NeighborList nl;
      CellVerletSearch search(0.34e-3);
      search.build(s, walls, {}, nl);
      s.v[0] = {u, 0, 0};
      NormalTerms nt;
      if (hertz) {
        HertzNoHistory law(true, q);
        law.compute(s, nl, walls, m, 1e-5, nullptr);
        nt = NormalHertz::terms(NormalHertz::coefficients(p, q), overlap, r, s.mass[0], 0);
      } else {
        HookeNoHistory law(true, q);
        law.compute(s, nl, walls, m, 1e-5, nullptr);
        nt = NormalHooke::terms(NormalHooke::coefficients(p, q), overlap, r, s.mass[0], 0);
      }
      const double expected = std::min(p.mu * nt.fn, nt.gt * u);
      EXPECT_NEAR(s.f[0].y, nt.fn, 1e-12 * nt.fn) << "u = " << u;
      EXPECT_NEAR(-s.f[0].x, expected, 1e-12 * nt.fn)
          << (hertz ? "hertz" : "hooke") << ", u = " << u;
      EXPECT_NEAR(s.torque[0].z, -(r - 0.5 * overlap) * expected, 1e-12 * nt.fn * r);
      EXPECT_EQ(norm(nl.wall_history[0]), 0.0);
    }
  }
}

}  // namespace
}  // namespace gd::sim
