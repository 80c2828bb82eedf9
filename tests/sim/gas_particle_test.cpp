// Particles in the gas: a single sphere settles at its terminal velocity (MFiX DEM06 with
// Schiller–Naumann; the Koch–Hill terminal velocity from the force balance), a block of fine
// droplet particles in a bulk bed below Umf carries less gas than the bulk beside it (SM S2b),
// and forces go the right way round in the DEM loop.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_fixtures.hpp"
#include "gas_fixtures.hpp"
#include "sim/gas/koch_hill_drag.hpp"
#include "sim/gas/vans_gas.hpp"

namespace gd::sim {
namespace {

// 100 µm, 2000 kg/m³ sphere released from rest into a 0.4 m/s upflow (MFiX DEM06), on
// 20 mm cells so that its own disturbance of the gas is negligible.
struct Settling {
  Box box{0.020, 0.400, 0.020};
  Simulation sim;
  Settling(const std::string& drag, double U) : sim(make(drag, U, box)) {}
  static Simulation make(const std::string& drag, double U, const Box& box) {
    System s;
    s.add({0.007, 0.390, 0.007}, 50e-6, 2000, 0);
    DemSettings d = test::no_gravity();
    d.gravity = {0, -9.80665, 0};
    d.box = box;
    GasSettings gs = test::vans(U, 0.020);
    gs.drag = drag;
    return Simulation(std::move(s), test::materials({{"fine", 100e-6, 2000, 5e6, 0.3, 0.9, 0.3}}),
                      WallSet::box(box, true), d, std::make_unique<VansGas>(gs, box, d.dt));
  }
  double vy() const { return sim.system().v[0].y; }
};

TEST(GasParticle, SchillerNaumannSphereFollowsMfixDem06) {
  Settling st("schiller_naumann", 0.4);
  // MFiX DEM06 (one-way coupled): v_p at t = 0.05, 0.1, 0.2, 0.35 s.
  const double t_ref[] = {0.05, 0.1, 0.2, 0.35};
  const double v_ref[] = {-0.04079, -0.05263, -0.05701, -0.05739};
  long done = 0;
  for (int k = 0; k < 4; ++k) {
    const long to = std::lround(t_ref[k] / 1e-5);
    st.sim.run(to - done);
    done = to;
    EXPECT_NEAR(st.vy(), v_ref[k], 0.02 * std::abs(v_ref[k])) << "t = " << t_ref[k];
  }
}

// Terminal slip w from V_p β(ε, |w|) w = m g, β Koch–Hill at the cell's ε (bisection).
double koch_hill_terminal_slip(double d, double rho_p, double eps, double g) {
  const KochHillDrag kh;
  double lo = 0, hi = 10;
  for (int it = 0; it < 200; ++it) {
    const double w = 0.5 * (lo + hi);
    (kh.beta({eps, d, w, 1.2, 1.8e-5}) * w < rho_p * g ? lo : hi) = w;
  }
  return 0.5 * (lo + hi);
}

TEST(GasParticle, KochHillSphereSettlesAtItsTerminalVelocity) {
  // Quiescent gas (a trickle: U must be > 0), the DEM06 upflow and a stronger one.
  for (const double U : {1e-6, 0.4, 0.5}) {
    Settling st("koch_hill", U);
    st.sim.run(40000);  // 0.4 s, about 7 relaxation times at the slowest
    const double eps = 1 - std::numbers::pi * 1e-12 / 6 / 8e-6;
    const double w = koch_hill_terminal_slip(100e-6, 2000, eps, 9.80665);
    const double want = U - w;
    EXPECT_NEAR(st.vy(), want, 0.02 * std::abs(want)) << "U " << U;
  }
}

TEST(GasParticle, DropletBlockCarriesLessGasThanTheBulkBesideIt) {
  const Box box{0.060, 0.100, 0.010};
  const double h = 0.005;
  for (const double eps : {0.42, 0.45}) {
    const double d_bulk = test::diameter_for(eps, h, 3), d_drop = test::diameter_for(eps, h, 5);
    System s;
    // Block: cells i 4..7, j 4..8; bulk elsewhere below 60 mm.
    const auto in_block = [&](Vec3 x) {
      const int i = static_cast<int>(x.x / h), j = static_cast<int>(x.y / h);
      return i >= 4 && i <= 7 && j >= 4 && j <= 8;
    };
    for (const int m : {3, 5}) {
      const double a = h / m;
      for (int k = 0; k < static_cast<int>(std::lround(box.thickness / a)); ++k)
        for (int j = 0; j < 12 * m; ++j)
          for (int i = 0; i < static_cast<int>(std::lround(box.width / a)); ++i) {
            const Vec3 x{(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a};
            if (in_block(x) != (m == 5)) continue;
            s.add(x, 0.5 * (m == 5 ? d_drop : d_bulk), m == 5 ? 6000 : 2500, m == 5 ? 1 : 0);
          }
    }
    // U/Umf = 0.95 for the bulk at this ε (Koch–Hill balance with the bed's weight).
    double lo = 0, hi = 5;
    for (int it = 0; it < 100; ++it) {
      const double U = 0.5 * (lo + hi);
      const double re = d_bulk * U * 1.2 / 1.8e-5;
      const double dp = 18 * 1.8e-5 * (1 - eps) *
                        (KochHillDrag::f0(eps) + 0.5 * KochHillDrag::f3(eps) * re) * U /
                        (d_bulk * d_bulk);
      (dp < (1 - eps) * 2500 * 9.81 ? lo : hi) = U;
    }
    const double U = 0.95 * 0.5 * (lo + hi);
    GasSettings gs = test::vans(U, h);
    gs.eps_clamp = 0;
    VansGas gas(gs, box, 1e-5);
    gas.couple(s, test::context(box, 0, 0));
    for (int k = 1; k <= 60; ++k) gas.couple(s, test::context(box, k * 1e-4, 1e-4));
    const auto& g = gas.grid();
    double block = 0, bulk = 0;
    int nb = 0, nu = 0;
    for (int k = 0; k < g.nz; ++k)
      for (int j = 5; j <= 7; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const std::size_t c = g.index(i, j, k);
          const double sup = gas.solver().eps[c] * gas.solver().cell_velocity(c).y;
          if (i >= 4 && i <= 7) {
            block += sup;
            ++nb;
          } else if (i <= 1 || i >= 10) {
            bulk += sup;
            ++nu;
          }
        }
    block /= nb;
    bulk /= nu;
    EXPECT_LT(block, 0.8 * bulk) << "eps " << eps << ": block " << block << " bulk " << bulk;
    EXPECT_GT(bulk, U) << "the gas bypasses the block through the bulk";
    EXPECT_GT(block, 0) << "but still flows up through it";
  }
}

TEST(GasParticle, DragIsImplicitInTheParticleVelocityEveryDemStep) {
  Settling st("koch_hill", 0.4);
  st.sim.run(5);  // between couplings: K_p, u_f frozen, v_p current
  const auto& gas = dynamic_cast<const VansGas&>(st.sim.gas());
  const System& s = st.sim.system();
  // f_fluid was evaluated at the half-step velocity of velocity Verlet.
  const Vec3 v_half = s.v[0] - (0.5 * 1e-5 * s.inv_mass[0]) * s.f[0];
  const Vec3 f =
      gas.explicit_force()[0] + gas.drag_coefficient()[0] * (gas.fluid_velocity()[0] - v_half);
  EXPECT_NEAR(s.f_fluid[0].y, f.y, 1e-12 * std::abs(f.y));
  EXPECT_GT(s.f_fluid[0].y, 0);
  // and changes between couplings as v_p changes (K_p and u_f frozen)
  const double f5 = s.f_fluid[0].y;
  st.sim.run(1);
  EXPECT_EQ(gas.couplings(), 1);
  EXPECT_NE(st.sim.system().f_fluid[0].y, f5);
}

}  // namespace
}  // namespace gd::sim
