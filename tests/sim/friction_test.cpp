// Coulomb friction of the tangential history model: the cap μ|F_n|, a block on a tilted wall
// at the friction angle, and rolling (which exercises the torques and contact arms).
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

// A sphere pressed onto the floor by a fixed overlap and dragged along x at constant speed
// without rotating: the tangential force grows as the spring stretches (plus damping) until it
// reaches μ F_n, then stays there while the sphere slides.
TEST(Coulomb, SphereDraggedOnAWallSlidesOnceFtReachesMuFn) {
  const ParticleType t = bulk_type();
  const Materials m = test::materials({t});
  WallSet walls;
  walls.add({{0, 1, 0}, 0.0, "floor"});
  System s;
  const double r = 0.5 * t.diameter, overlap = 0.02e-3, u = 0.01, dt = 1e-5;
  s.add({0.01, r - overlap, 0.01}, r, t.density, 0);
  NeighborList nl;
  CellVerletSearch search(0.34e-3);
  search.build(s, walls, {}, nl);
  HertzMindlinHistory law;
  const PairCoefficients& c = m.pair(0, 0);
  const NormalHertz::Coefficients h = NormalHertz::coefficients(c, {});
  const double a = std::sqrt(r * overlap);
  const double fn = h.kn_c * a * overlap;  // v_n = 0
  const double kt = h.kt_c * a;
  const double gt = h.gt_c * std::sqrt(a * s.mass[0]);
  const double t_slip = c.mu * fn / (kt * u);  // spring alone reaches the cap
  bool sliding = false;
  long first_slide = -1;
  for (long k = 1; k <= 2 * static_cast<long>(t_slip / dt) + 10; ++k) {
    s.v[0] = {u, 0, 0};
    s.x[0].x += u * dt;
    law.compute(s, nl, walls, m, dt, nullptr);
    ASSERT_NEAR(s.f[0].y, fn, 1e-9 * fn);
    const double ft = -s.f[0].x;  // opposes the motion
    // The Coulomb limit caps the spring part k_t|ξ|; LIGGGHTS adds the damping −γ_t v_t after
    // the check, so while sticking |F_t| itself may exceed μF_n by γ_t|v_t|.
    ASSERT_LE(kt * norm(nl.wall_history[0]), c.mu * fn * (1 + 1e-12)) << "step " << k;
    const double spring = kt * u * dt * static_cast<double>(k);
    if (spring <= c.mu * fn * (1 - 1e-9)) {
      // Sticking: spring + tangential damping (LIGGGHTS: F_t = −k_t ξ − γ_t v_t).
      EXPECT_NEAR(ft, spring + gt * u, 1e-9 * fn) << "step " << k;
      EXPECT_FALSE(sliding);
    } else if (spring >= c.mu * fn * (1 + 1e-9)) {
      if (!sliding) first_slide = k;
      sliding = true;
      EXPECT_NEAR(ft, c.mu * fn, 1e-12 * fn) << "step " << k;
      // While sliding, ξ is held at the cap: F_t/k_t.
      EXPECT_NEAR(norm(nl.wall_history[0]), c.mu * fn / kt, 1e-12);
    }
  }
  EXPECT_TRUE(sliding);
  EXPECT_NEAR(static_cast<double>(first_slide) * dt, t_slip, 2 * dt);
  // The torque of the tangential force about the centre, arm R − δ/2 (LIGGGHTS' contact arm).
  EXPECT_NEAR(s.torque[0].z, -(r - 0.5 * overlap) * c.mu * fn, 1e-12);
}

// A block of bulk spheres — a 3 × 3 raft, touching — on a wall tilted by θ, gravity vertical.
// The spheres' rotation is locked (infinite moment of inertia): spheres free to rotate roll
// down any incline (see Rolling below), so only a block that cannot roll has a friction angle.
// (A tetrahedron, three spheres and one on top, is no block either: once it slides, friction
// at the wall is used up along the slope and the top sphere wedges the base apart.) Returns how
// far the block's centre of mass moved down the slope in `duration`.
double raft_slide(double theta_deg, double duration) {
  const double th = theta_deg * std::numbers::pi / 180;
  const ParticleType t = bulk_type();
  const Materials m = test::materials({t});
  const Vec3 n{-std::sin(th), std::cos(th), 0};  // wall normal
  const Vec3 up{std::cos(th), std::sin(th), 0};  // up the slope
  const Vec3 lat{0, 0, 1};
  WallSet walls;
  walls.add({n, 0.0, "slope"});
  const double r = 0.5 * t.diameter, gap = 1e-7, pitch = 2 * r + gap;
  System s;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      s.add((a * pitch) * up + (b * pitch) * lat + (r + gap) * n, r, t.density, 0);
  for (std::size_t i = 0; i < s.size(); ++i) s.inv_inertia[i] = 0;
  DemSettings d;
  d.gravity = {0, -9.81, 0};
  Simulation sim(std::move(s), m, walls, d);
  const auto com_u = [&] {
    double c = 0;
    for (const auto& p : sim.system().x) c += dot(p, up);
    return c / static_cast<double>(sim.system().size());
  };
  // The first contact with the wall: let it settle before measuring from rest-equivalent.
  sim.run(2000);
  double v0 = 0;
  for (const auto& v : sim.system().v) v0 += dot(v, up);
  v0 /= static_cast<double>(sim.system().size());
  const double u0 = com_u();
  sim.run(static_cast<long>(duration / d.dt));
  return u0 - com_u() + v0 * duration;
}

TEST(Coulomb, BlockOnATiltedWallStartsSlidingAtTheFrictionAngle) {
  const double mu = bulk_type().friction;
  const double phi = std::atan(mu) * 180 / std::numbers::pi;  // 25.2°
  const double duration = 0.2;
  const double below = raft_slide(phi - 2, duration);
  const double above = raft_slide(phi + 2, duration);
  // Below: only the elastic creep of the tangential springs (micrometres).
  EXPECT_LT(std::abs(below), 20e-6) << "moved " << below << " m at " << phi - 2 << " deg";
  // Above: sliding with a = g (sin θ − μ cos θ).
  const double th = (phi + 2) * std::numbers::pi / 180;
  const double expected = 0.5 * 9.81 * (std::sin(th) - mu * std::cos(th)) * duration * duration;
  EXPECT_NEAR(above, expected, 0.02 * expected) << "at " << phi + 2 << " deg";
}

// A single sphere free to rotate rolls without slipping down a slope with a = 5/7 g sin θ while
// tan θ < 7/2 μ, and slips with a = g (sin θ − μ cos θ) beyond.
double sphere_on_slope(double theta_deg, double mu, double duration, double* spin = nullptr) {
  const double th = theta_deg * std::numbers::pi / 180;
  ParticleType t = bulk_type();
  t.friction = mu;
  const Materials m = test::materials({t});
  const Vec3 n{-std::sin(th), std::cos(th), 0};
  const Vec3 up{std::cos(th), std::sin(th), 0};
  WallSet walls;
  walls.add({n, 0.0, "slope"});
  const double r = 0.5 * t.diameter;
  System s;
  s.add((r + 1e-7) * n, r, t.density, 0);
  DemSettings d;
  d.gravity = {0, -9.81, 0};
  Simulation sim(std::move(s), m, walls, d);
  sim.run(1000);
  const double u0 = dot(sim.system().x[0], up);
  const double v0 = dot(sim.system().v[0], up);
  sim.run(static_cast<long>(duration / d.dt));
  if (spin) *spin = sim.system().omega[0].z * r / -dot(sim.system().v[0], up);
  return u0 - dot(sim.system().x[0], up) + v0 * duration;  // from rest-equivalent
}

TEST(Rolling, SphereRollsDownASlopeWithFiveSeventhsGSinTheta) {
  const double duration = 0.1, th = 15 * std::numbers::pi / 180;
  double spin = 0;
  const double moved = sphere_on_slope(15, 0.47, duration, &spin);
  const double expected = 0.5 * 5.0 / 7.0 * 9.81 * std::sin(th) * duration * duration;
  EXPECT_NEAR(moved, expected, 0.02 * expected);
  EXPECT_NEAR(spin, 1.0, 0.02);  // ω R = v: no slip
}

TEST(Rolling, SphereSlipsBeyondTanThetaSevenHalvesMu) {
  const double mu = 0.1, duration = 0.1, th = 30 * std::numbers::pi / 180;  // tan 30° > 0.35
  double spin = 0;
  const double moved = sphere_on_slope(30, mu, duration, &spin);
  const double expected = 0.5 * 9.81 * (std::sin(th) - mu * std::cos(th)) * duration * duration;
  EXPECT_NEAR(moved, expected, 0.02 * expected);
  EXPECT_LT(spin, 0.9);  // slipping: ω R < v
}

}  // namespace
}  // namespace gd::sim
