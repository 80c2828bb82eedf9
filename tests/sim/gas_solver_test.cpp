// The VANS solver against closed forms: plug flow in an empty box, the Koch–Hill pressure drop
// of a fixed uniform bed, CFDEM's Ksl against the direct sum, mass conservation per cell.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gas_fixtures.hpp"
#include "sim/gas/koch_hill_drag.hpp"
#include "sim/gas/vans_gas.hpp"

namespace gd::sim {
namespace {

using test::context;
using test::vans;

void run_couplings(VansGas& gas, System& s, const Box& box, int n) {
  const double T = gas.interval() * 1e-5;
  gas.couple(s, context(box, 0, 0));
  for (int k = 1; k <= n; ++k) gas.couple(s, context(box, k * T, T));
}

TEST(GasSolver, EmptyBoxCarriesPlugFlow) {
  for (const double U : {0.3, 1.0, 2.5}) {
    const Box box{0.020, 0.060, 0.010};
    VansGas gas(vans(U), box, 1e-5);
    System s;
    run_couplings(gas, s, box, 30);
    const VansSolver& f = gas.solver();
    for (double v : f.u[1]) EXPECT_NEAR(v, U, 1e-6 * U);
    for (double v : f.u[0]) EXPECT_NEAR(v, 0, 1e-6 * U);
    for (double v : f.u[2]) EXPECT_NEAR(v, 0, 1e-6 * U);
    for (double p : f.p) EXPECT_NEAR(p, 0, 1e-9);
    EXPECT_LT(f.continuity_residual(1e-4), 1e-12);
  }
}

// −dp/dy = 18 μ (1−ε) (F0 + ½ F3 Re) U / d², Re = d U / ν (model A with Ksl = (1−ε) β).
double koch_hill_gradient(double eps, double d, double U, double mu, double rho) {
  const double re = d * U * rho / mu;
  return 18 * mu * (1 - eps) * (KochHillDrag::f0(eps) + 0.5 * KochHillDrag::f3(eps) * re) * U /
         (d * d);
}

TEST(GasSolver, FixedUniformBedGivesTheKochHillPressureDrop) {
  const Box box{0.020, 0.100, 0.010};
  const double h = 0.005;
  for (const double eps : {0.40, 0.45, 0.55, 0.70})
    for (const double U : {0.5, 1.0}) {
      const double d = test::diameter_for(eps, h, 3);
      System s = test::lattice_bed(box, h, 3, d, 12);
      GasSettings gs = vans(U, h);
      gs.eps_clamp = 0;  // the closure at the bed's own ε
      VansGas gas(gs, box, 1e-5);
      run_couplings(gas, s, box, 40);
      const auto& g = gas.grid();
      EXPECT_NEAR(gas.eps_next()[g.index(1, 5, 0)], eps, 1e-9);
      const auto& p = gas.solver().p;
      // Over the bed's interior, away from its bottom and surface.
      const double dpdy = (p[g.index(1, 9, 1)] - p[g.index(1, 2, 1)]) / (7 * h) * gs.density;
      const double want = koch_hill_gradient(eps, d, U, gs.viscosity, gs.density);
      EXPECT_NEAR(-dpdy, want, 0.02 * want) << "eps " << eps << " U " << U;
      EXPECT_NEAR(-dpdy, want, 1e-4 * want) << "eps " << eps << " U " << U;
      EXPECT_LT(gas.solver().continuity_residual(1e-4), 1e-9);
    }
}

TEST(GasSolver, NoteReferenceGradientsAtEps040) {
  // The note's V2 figures for the bulk particle: 5.50 and 15.68 kPa/m at ε 0.40.
  EXPECT_NEAR(koch_hill_gradient(0.40, 1.7e-3, 0.5, 1.8e-5, 1.2), 5.50e3, 0.01e3);
  EXPECT_NEAR(koch_hill_gradient(0.40, 1.7e-3, 1.0, 1.8e-5, 1.2), 15.68e3, 0.01e3);
  EXPECT_NEAR(koch_hill_gradient(0.45, 1.7e-3, 1.0, 1.8e-5, 1.2), 8.76e3, 0.01e3);
}

TEST(GasSolver, CfdemKslEqualsTheDirectSumInAUniformBed) {
  const Box box{0.020, 0.060, 0.010};
  const double h = 0.005;
  for (const double eps : {0.42, 0.6})
    for (const double vy : {0.0, 0.05}) {
      const double d = test::diameter_for(eps, h, 3);
      System s = test::lattice_bed(box, h, 3, d, 6);
      for (auto& v : s.v) v = {0, vy, 0};
      VansGas gas(vans(0.8, h), box, 1e-5);
      run_couplings(gas, s, box, 5);
      gas.couple(s, context(box, 1, 1e-4));
      const auto& g = gas.grid();
      for (int j = 1; j < 5; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const std::size_t c = g.index(i, j, 0);
          // Σ_p w V_p β_p / V_c over the particles of the cell (all wholly inside it).
          double direct = 0, uf = 0;
          for (std::size_t q = 0; q < s.size(); ++q) {
            if (g.cell_index(s.x[q]) != c) continue;
            direct += s.drag_coefficient[q];
            uf = s.fluid_velocity[q].y;  // the flow the forces saw (one step behind)
          }
          direct /= g.cell_volume();
          EXPECT_GT(direct, 0);
          EXPECT_NEAR(gas.ksl_next()[c], direct, 1e-9 * direct);
          // Us is the particles' velocity, and K_p the closure's at the cell's ε and slip.
          EXPECT_NEAR(gas.us_next()[c].y, vy, 1e-12);
          const double vp = std::numbers::pi * d * d * d / 6;
          const double slip = uf - vy;
          const double beta = KochHillDrag().beta({gas.eps_next()[c], d, slip, 1.2, 1.8e-5});
          EXPECT_NEAR(direct, 27 * vp * beta / g.cell_volume(), 1e-6 * direct)
              << "j " << j << " i " << i << " eps " << eps << " vy " << vy << " uf " << uf
              << " cell eps " << gas.eps_next()[c];
        }
    }
}

// n bulk spheres (0.85 mm) at random 1 mm or more inside the box and below y_top, moving at up
// to 0.1 m/s per component.
System random_moving_bed(const Box& box, double y_top, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.001, box.width - 0.001), uy(0.001, y_top),
      uz(0.001, box.thickness - 0.001), uv(-0.1, 0.1);
  System s;
  for (int k = 0; k < n; ++k) {
    s.add({ux(rng), uy(rng), uz(rng)}, 0.85e-3, 2500, 0);
    s.v.back() = {uv(rng), uv(rng), uv(rng)};
  }
  return s;
}

TEST(GasSolver, MassIsConservedCellByCellInARandomBed) {
  for (const unsigned seed : {3u, 11u}) {
    const Box box{0.030, 0.060, 0.010};
    System s = random_moving_bed(box, 0.040, 600, seed);
    VansGas gas(vans(1.0), box, 1e-5);
    const double T = 1e-4;
    gas.couple(s, context(box, 0, 0));
    for (int k = 1; k <= 20; ++k) {
      for (std::size_t i = 0; i < s.size(); ++i) s.x[i] += T * s.v[i];
      for (auto& x : s.x) {
        x.x = std::clamp(x.x, 1e-4, 0.0299);
        x.y = std::clamp(x.y, 1e-4, 0.0599);
        x.z = std::clamp(x.z, 1e-4, 0.0099);
      }
      gas.couple(s, context(box, k * T, T));
      EXPECT_LT(gas.status().continuity, 1e-9) << "step " << k;
    }
    // Outflow = inflow: Σ over the outlet faces of ε u S equals U × inlet area.
    const auto& g = gas.grid();
    double out = 0;
    for (int k = 0; k < g.nz; ++k)
      for (int i = 0; i < g.nx; ++i) out += gas.solver().face_flux(1, g.face_index(1, i, g.ny, k));
    EXPECT_NEAR(out, 1.0 * box.width * box.thickness, 1e-8 * out);
  }
}

// The preconditioner changes the path to the solution, not the solution: a random moving bed
// solved with the multigrid V-cycle and with incomplete Cholesky gives the same flow to the
// CG tolerance's order, and both conserve mass.
TEST(GasSolver, MultigridAndIncompleteCholeskyGiveTheSameFlow) {
  for (const unsigned seed : {5u, 17u}) {
    const Box box{0.040, 0.080, 0.010};
    System s = random_moving_bed(box, 0.050, 1500, seed);
    GasSettings mg = vans(1.0), ic = vans(1.0);
    ic.preconditioner = "ic";
    VansGas a(mg, box, 1e-5), b(ic, box, 1e-5);
    const double T = 1e-4;
    a.couple(s, context(box, 0, 0));
    b.couple(s, context(box, 0, 0));
    for (int k = 1; k <= 10; ++k) {
      a.couple(s, context(box, k * T, T));
      b.couple(s, context(box, k * T, T));
      EXPECT_LT(a.status().continuity, 1e-9);
      EXPECT_LT(b.status().continuity, 1e-9);
      EXPECT_LT(a.status().iterations, b.status().iterations) << "step " << k;
    }
    double pmax = 0, dp = 0;
    for (std::size_t c = 0; c < a.solver().p.size(); ++c) {
      pmax = std::max(pmax, std::abs(b.solver().p[c]));
      dp = std::max(dp, std::abs(a.solver().p[c] - b.solver().p[c]));
    }
    EXPECT_GT(pmax, 0);
    EXPECT_LT(dp, 1e-6 * pmax);
    for (std::size_t f = 0; f < a.solver().u[1].size(); ++f)
      EXPECT_NEAR(a.solver().u[1][f], b.solver().u[1][f], 1e-6);
  }
}

TEST(GasSolver, BlendIsTheNewFieldAtOneCfdStepPerCoupling) {
  const std::vector<double> prev{0.3, 0.9, 1.0}, next{0.41, 0.77, 0.123456789};
  std::vector<double> out;
  VansGas::blend(prev, next, 1.0, out);
  EXPECT_EQ(out, next);
  VansGas::blend(prev, next, 0.5, out);
  EXPECT_DOUBLE_EQ(out[0], 0.355);
  // A coupling at the paper's 10:1 runs one CFD step whose ε is exactly the new ε.
  const Box box{0.020, 0.060, 0.010};
  System s = test::lattice_bed(box, 0.005, 3, test::diameter_for(0.5, 0.005, 3), 4);
  VansGas gas(vans(0.5), box, 1e-5);
  EXPECT_EQ(gas.substeps(), 1);
  run_couplings(gas, s, box, 2);
  for (auto& x : s.x) x.y += 1e-4;
  gas.couple(s, context(box, 1, 1e-4));
  EXPECT_EQ(gas.solver().eps, gas.eps_next());
  EXPECT_EQ(gas.solver().ksl, gas.ksl_next());
  // Two CFD steps per coupling blend half-way first.
  GasSettings gs2 = vans(0.5);
  gs2.coupling_interval = 20;
  VansGas gas2(gs2, box, 1e-5);
  EXPECT_EQ(gas2.substeps(), 2);
}

}  // namespace
}  // namespace gd::sim
