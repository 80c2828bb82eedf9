// Whole-system dynamics: energy conservation without dissipation, the vibrating container
// (resting layer at Γ < 1, lift-off at Γ > 1), and thread-count independence.
#include <omp.h>

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "sim/coupled/simulation.hpp"
#include "sim/dem/energy.hpp"
#include "sim/scene/lattice.hpp"
#include "tests/sim/dem_fixtures.hpp"

namespace gd::sim {
namespace {

using test::bulk_type;

// A granular gas in a closed box: e = 1, μ = 0, no gravity.
Simulation elastic_gas(int nx, int ny, int nz, double speed,
                       const DemSettings& settings = test::no_gravity()) {
  ParticleType t = bulk_type();
  t.restitution = 1.0;
  t.friction = 0.0;
  const double s = 2.6e-3;
  Box box{nx * s, ny * s, nz * s};
  LatticeSpec spec;
  spec.lo = {0.5 * s, 0.5 * s, 0.5 * s};
  spec.hi = {box.width - 0.5 * s, box.height - 0.5 * s, box.thickness - 0.5 * s};
  spec.spacing = s;
  spec.jitter = 0.2e-3;
  Random rng(7);
  System sys;
  for (const Vec3& p : jittered_lattice(spec, rng)) {
    sys.add(p, 0.5 * t.diameter, t.density, 0);
    sys.v.back() = {rng.uniform(-speed, speed), rng.uniform(-speed, speed),
                    rng.uniform(-speed, speed)};
  }
  return Simulation(std::move(sys), test::materials({t}), WallSet::box(box, true), settings);
}

double relative_energy_drift(Simulation& sim, long steps) {
  sim.setup();
  const auto total = [&] {
    return energy(sim.system(), sim.neighbors(), sim.walls(), sim.materials(), sim.contact_model(),
                  {})
        .total();
  };
  const double e0 = total();
  double worst = 0;
  for (long k = 0; k < steps; k += 1000) {
    sim.run(1000);
    worst = std::max(worst, std::abs(total() - e0) / e0);
  }
  return worst;
}

// Speeds up to 0.1 m/s per axis, above the container's peak speed Aω = 0.063 m/s of the
// paper. (The energy error of velocity Verlet per Hertzian collision, from the force's
// non-smooth onset, grows with the impact speed: at ±0.3 m/s the drift reaches 1.4e-4 in
// 2e4 steps.)
TEST(Energy, ConservedWithoutDissipationLight) {
  Simulation sim = elastic_gas(5, 5, 3, 0.1);
  EXPECT_LT(relative_energy_drift(sim, 20000), 1e-4);
}

// The same gas with the linear spring (its elastic energy ½ k_n δ²), stiffness set for 0.1 m/s.
// The spring's force has a kink at first touch (Hertz's rises as δ^(3/2)), so velocity Verlet
// errs more per collision: over the same 0.2 s the drift is 3.9e-4 at dt = 1e-5 s and 1.2e-4 at
// 5e-6 (second order); hence the smaller step.
TEST(Energy, ConservedWithoutDissipationHooke) {
  DemSettings d = test::no_gravity(2.5e-6);
  d.contact_model = "hooke";
  d.law.characteristic_velocity = 0.1;
  Simulation sim = elastic_gas(5, 5, 3, 0.1, d);
  EXPECT_LT(relative_energy_drift(sim, 80000), 1e-4);
}

TEST(Energy, SlowConservedWithoutDissipationOver1e5Steps) {
  Simulation sim = elastic_gas(8, 8, 4, 0.1);
  const double drift = relative_energy_drift(sim, 100000);
  EXPECT_LT(drift, 1e-4);
  RecordProperty("relative_drift", std::to_string(drift));
}

// A single layer of bulk spheres resting on the floor of a box vibrated at amplitude A and the
// frequency that gives Γ. Returns the fraction of steps (over the last periods) in which no
// particle touches the floor.
double airborne_fraction(double gamma, int periods) {
  const ParticleType t = bulk_type();
  const double r = 0.5 * t.diameter, A = 1e-3, g = 9.81;
  const double f = std::sqrt(gamma * g / A) / (2 * std::numbers::pi);
  const int nx = 6, nz = 3;
  Box box{nx * 2 * r * 1.01, 0.05, nz * 2 * r * 1.01};
  System s;
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < nz; ++k)
      s.add({(2 * i + 1) * r * 1.01, r, (2 * k + 1) * r * 1.01}, r, t.density, 0);
  DemSettings d;
  d.gravity = {0, -g, 0};
  Simulation sim(std::move(s), test::materials({t}), WallSet::box(box, false), d);
  sim.run(5000);  // settle on the floor without vibration
  sim.settings().vibration = {A, f, 0};
  // Start the clock at a whole number of periods so the drive starts at δ = 0.
  const long per_period = std::lround(1.0 / (f * d.dt));
  long airborne = 0, total = 0;
  for (long k = 0; k < periods * per_period; ++k) {
    sim.step();
    if (k < per_period) continue;  // transient
    bool any = false;
    for (std::size_t i = 0; i < sim.system().size(); ++i)
      any = any || sim.system().x[i].y < sim.system().radius[i];
    airborne += !any;
    ++total;
  }
  return static_cast<double>(airborne) / static_cast<double>(total);
}

TEST(Vibration, LayerStaysOnTheFloorBelowGammaOne) {
  EXPECT_EQ(airborne_fraction(0.5, 3), 0.0);
  EXPECT_EQ(airborne_fraction(0.9, 3), 0.0);
}

TEST(Vibration, LayerLiftsOffAboveGammaOne) {
  EXPECT_GT(airborne_fraction(2.0, 3), 0.1);
  EXPECT_GT(airborne_fraction(1.2, 3), 0.0);
}

TEST(Vibration, EffectiveGravityInTheContainerFrame) {
  const Vibration v{1e-3, 10, 0};
  const double w = 2 * std::numbers::pi * 10;
  EXPECT_NEAR(v.gamma(9.81), 1e-3 * w * w / 9.81, 1e-12);
  // δ = A sin ωt: at the top of the stroke (ωt = π/2) the bed is lightest.
  const Vec3 top = v.effective_gravity({0, -9.81, 0}, 0.025);
  EXPECT_NEAR(top.y, -9.81 + 1e-3 * w * w, 1e-9);
  const Vec3 bottom = v.effective_gravity({0, -9.81, 0}, 0.075);
  EXPECT_NEAR(bottom.y, -9.81 - 1e-3 * w * w, 1e-9);
}

// The serial and the threaded force loops sum in the same order: any thread count gives the
// same bits, for every law the traversal carries.
struct LawName {
  const char* model;
  const char* tangential;
};
class Threads : public ::testing::TestWithParam<LawName> {};

TEST_P(Threads, ResultsDoNotDependOnTheThreadCount) {
  const LawName law = GetParam();
  const auto final_state = [&](int threads) {
    omp_set_num_threads(threads);
    ParticleType t = bulk_type();
    Box box{0.02, 0.05, 0.006};
    LatticeSpec spec;
    spec.lo = {1e-3, 1e-3, 1e-3};
    spec.hi = {0.019, 0.03, 0.005};
    spec.spacing = 1.9e-3;
    spec.jitter = 0.05e-3;
    Random rng(3);
    System s;
    for (const Vec3& p : jittered_lattice(spec, rng)) s.add(p, 0.5 * t.diameter, t.density, 0);
    DemSettings d;
    d.vibration = {1e-3, 10, 0};
    d.min_particles_per_thread = 1;  // use every thread even on this small system
    d.contact_model = law.model;
    d.tangential_model = law.tangential;
    if (d.contact_model == "hooke") d.law.characteristic_velocity = 0.2;
    Simulation sim(std::move(s), test::materials({t}), WallSet::box(box, true), d);
    sim.run(1500);
    return sim.system();
  };
  const int saved = omp_get_max_threads();
  const System a = final_state(1), b = final_state(2), c = final_state(3);
  omp_set_num_threads(saved);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a.x == b.x && a.v == b.v && a.omega == b.omega && a.id == b.id);
  EXPECT_TRUE(a.x == c.x && a.v == c.v && a.omega == c.omega);
}

INSTANTIATE_TEST_SUITE_P(
    Laws, Threads,
    ::testing::Values(LawName{"hertz_mindlin", "history"}, LawName{"hertz", "no_history"},
                      LawName{"hooke", "history"}, LawName{"hooke", "no_history"}),
    [](const auto& info) { return std::string(info.param.model) + "_" + info.param.tangential; });

}  // namespace
}  // namespace gd::sim
