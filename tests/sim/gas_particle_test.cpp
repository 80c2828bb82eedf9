// Particles in the gas: a single sphere settles at its terminal velocity (MFiX DEM06 with
// Schiller–Naumann; the Koch–Hill terminal velocity from the force balance), a block of fine
// droplet particles in a bulk bed below Umf carries less gas than the bulk beside it (SM S2b),
// and forces go the right way round in the DEM loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "dem_fixtures.hpp"
#include "gas_fixtures.hpp"
#include "sim/gas/koch_hill_drag.hpp"
#include "sim/gas/vans_gas.hpp"
#include "sim/gas/void_fraction.hpp"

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
  const Vec3 f = s.explicit_force[0] + s.drag_coefficient[0] * (s.fluid_velocity[0] - v_half);
  EXPECT_NEAR(s.f_fluid[0].y, f.y, 1e-12 * std::abs(f.y));
  EXPECT_GT(s.f_fluid[0].y, 0);
  // and changes between couplings as v_p changes (K_p and u_f frozen)
  const double f5 = s.f_fluid[0].y;
  st.sim.run(1);
  EXPECT_EQ(gas.couplings(), 1);
  EXPECT_NE(st.sim.system().f_fluid[0].y, f5);
}

// The divided model one marker at a time, as it was written first: the reference for the
// per-axis version.
ParticleCells reference_divided_weights(const System& s, const GasGrid& g) {
  const auto& mk = DividedVoidFraction::markers();
  const double w1 = 1.0 / static_cast<double>(mk.size());
  ParticleCells out;
  out.stride = 8;
  out.count.assign(s.size(), 0);
  out.cell.resize(s.size() * 8);
  out.weight.resize(s.size() * 8);
  const int n3[3] = {g.nx, g.ny, g.nz};
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 x = s.x[i];
    const double r = s.radius[i];
    const auto home = g.cell_of(x);
    const std::size_t base = i * 8;
    const double xc[3] = {x.x, x.y, x.z};
    bool inside = true;
    for (std::size_t d = 0; d < 3; ++d) {
      const double lo = home[d] * g.h;
      if (xc[d] - r < lo || xc[d] + r > lo + g.h) inside = false;
    }
    if (inside) {
      out.count[i] = 1;
      out.cell[base] = static_cast<std::uint32_t>(g.index(home[0], home[1], home[2]));
      out.weight[base] = 1.0;
      continue;
    }
    std::size_t used = 0;
    for (const Vec3& m : mk) {
      const double p[3] = {xc[0] + r * m.x, xc[1] + r * m.y, xc[2] + r * m.z};
      int c3[3];
      for (std::size_t d = 0; d < 3; ++d) {
        const double lo = home[d] * g.h;
        const int c = home[d] + (p[d] >= lo + g.h) - (p[d] < lo);
        c3[d] = std::clamp(c, 0, n3[d] - 1);
      }
      const auto c = static_cast<std::uint32_t>(g.index(c3[0], c3[1], c3[2]));
      std::size_t q = 0;
      while (q < used && out.cell[base + q] != c) ++q;
      if (q == used) {
        out.cell[base + q] = c;
        out.weight[base + q] = 0;
        ++used;
      }
      out.weight[base + q] += w1;
    }
    out.count[i] = static_cast<std::uint8_t>(used);
  }
  return out;
}

// Spheres anywhere in the box, many of them on faces, edges and corners of cells and
// against (or a little through) the walls, where the clamp folds the outer cells back.
System random_spheres(const Box& box, double h, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  System s;
  const double lim[3] = {box.width, box.height, box.thickness};
  for (int k = 0; k < n; ++k) {
    const double r = (0.05 + 0.44 * u(rng)) * h;
    double x[3];
    for (std::size_t d = 0; d < 3; ++d) {
      const double pick = u(rng);
      if (pick < 0.5) {
        x[d] = u(rng) * lim[d];
      } else if (pick < 0.8) {
        // on a cell face or a wall, give or take a rounding
        const double face = std::floor(u(rng) * (lim[d] / h + 1)) * h;
        x[d] = face + (u(rng) - 0.5) * 1e-12;
      } else {
        // touching a face or a wall from either side, or a little through the wall
        const double face = std::floor(u(rng) * (lim[d] / h + 1)) * h;
        x[d] = face + (u(rng) < 0.5 ? -r : r) * (0.9 + 0.2 * u(rng));
      }
    }
    s.add({x[0], x[1], x[2]}, r, 2500, 0);
    s.v.back() = {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
  }
  return s;
}

TEST(GasParticle, DividedWeightsAreTheOneMarkerAtATimeWeights) {
  const double h = 0.005;
  const Box box{4 * h, 3 * h, 2 * h};
  const GasGrid g = grid_covering(box.width, box.height, box.thickness, h);
  const System s = random_spheres(box, h, 20000, 11);
  const ParticleCells want = reference_divided_weights(s, g);
  long straddling = 0;
  for (const int threads : {1, 3}) {
    ParticleCells got;
    DividedVoidFraction().weights(s, g, got, threads);
    ASSERT_EQ(got.stride, want.stride);
    ASSERT_EQ(got.count, want.count) << threads << " threads";
    for (std::size_t i = 0; i < s.size(); ++i) {
      double sum = 0;
      for (std::size_t q = 0; q < want.count[i]; ++q) {
        const std::size_t k = i * 8 + q;
        ASSERT_EQ(got.cell[k], want.cell[k]) << "particle " << i << " slot " << q;
        ASSERT_EQ(got.weight[k], want.weight[k]) << "particle " << i << " slot " << q;
        sum += got.weight[k];
      }
      EXPECT_NEAR(sum, 1.0, 1e-14) << "particle " << i;
      straddling += threads == 1 && want.count[i] > 1;
    }
  }
  // The draw does reach the folded and the many-cell cases.
  EXPECT_GT(straddling, 10000);
  EXPECT_GT(std::count(want.count.begin(), want.count.end(), std::uint8_t{8}), 100);
}

// Every cell field and particle term of a coupling is the same bits on 1, 2 and 3 threads,
// and the void fraction is what void_fraction() gives.
TEST(GasParticle, CouplingIsBitIdenticalOnAnyThreadCount) {
  const double h = 0.005;
  const Box box{8 * h, 6 * h, 4 * h};
  const System s0 = random_spheres(box, h, 1500, 5);
  std::vector<std::unique_ptr<VansGas>> runs;
  std::vector<System> systems;
  for (const int threads : {1, 2, 3}) {
    System& s = systems.emplace_back(s0);
    auto gas = std::make_unique<VansGas>(test::vans(0.5, h), box, 1e-5);
    CouplingContext c = test::context(box, 0, 0);
    c.threads = threads;
    gas->couple(s, c);
    if (threads == 1) {
      ParticleCells pc;
      DividedVoidFraction().weights(s, gas->grid(), pc, 1);
      std::vector<double> eps;
      const VoidFractionResult vr =
          void_fraction(s, gas->grid(), pc, gas->settings().alpha_min, eps);
      EXPECT_EQ(eps, gas->eps_next());
      EXPECT_EQ(vr.lost_volume, gas->status().lost_volume);
      EXPECT_GT(vr.floored_cells, 0) << "the draw reaches the alpha_min floor";
    }
    c.time = 1e-4;
    c.interval = 1e-4;
    gas->couple(s, c);
    runs.push_back(std::move(gas));
  }
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const VansGas& a = *runs[0];
    const VansGas& b = *runs[k];
    EXPECT_EQ(a.eps_next(), b.eps_next());
    EXPECT_EQ(a.ksl_next(), b.ksl_next());
    const System& sa = systems[0];
    const System& sb = systems[k];
    EXPECT_EQ(sa.drag_coefficient, sb.drag_coefficient);
    EXPECT_EQ(a.solver().p, b.solver().p);
    for (std::size_t c = 0; c < a.us_next().size(); ++c)
      EXPECT_TRUE(a.us_next()[c] == b.us_next()[c]) << "cell " << c;
    for (std::size_t i = 0; i < s0.size(); ++i) {
      EXPECT_TRUE(sa.fluid_velocity[i] == sb.fluid_velocity[i]) << "particle " << i;
      EXPECT_TRUE(sa.explicit_force[i] == sb.explicit_force[i]) << "particle " << i;
    }
  }
}

// The frozen terms are the particles' own arrays: through any reorder (a neighbour-list
// rebuild) each particle keeps its own, and apply() gives it its own force.
TEST(GasParticle, FrozenTermsFollowTheParticlesThroughAReorder) {
  const double h = 0.005;
  const Box box{8 * h, 6 * h, 4 * h};
  System s = random_spheres(box, h, 1500, 9);
  VansGas gas(test::vans(0.5, h), box, 1e-5);
  gas.couple(s, test::context(box, 0, 0));
  std::mt19937_64 rng(3);
  std::vector<double> k_by_id(s.size());
  std::vector<Vec3> uf_by_id(s.size()), fe_by_id(s.size());
  const auto record = [&] {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto id = static_cast<std::size_t>(s.id[i]);
      k_by_id[id] = s.drag_coefficient[i];
      uf_by_id[id] = s.fluid_velocity[i];
      fe_by_id[id] = s.explicit_force[i];
    }
  };
  const auto expect_own = [&](const char* when) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto id = static_cast<std::size_t>(s.id[i]);
      ASSERT_EQ(s.drag_coefficient[i], k_by_id[id]) << when << ": particle " << i;
      ASSERT_TRUE(s.fluid_velocity[i] == uf_by_id[id]) << when << ": particle " << i;
      ASSERT_TRUE(s.explicit_force[i] == fe_by_id[id]) << when << ": particle " << i;
      const Vec3 f = fe_by_id[id] + k_by_id[id] * (uf_by_id[id] - s.v[i]);
      // (to rounding: this file may contract to fused multiply-adds, the library does not)
      ASSERT_LE(norm(s.f_fluid[i] - f), 1e-14 * norm(f)) << when << ": particle " << i;
    }
  };
  record();
  EXPECT_GT(*std::max_element(k_by_id.begin(), k_by_id.end()), 0) << "the gas froze a drag";
  for (const int threads : {1, 2}) {
    gas.apply(s, threads);
    expect_own("as coupled");
    std::vector<std::int32_t> order(s.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    s.permute(order);
    for (Vec3& v : s.v) v = 0.5 * v;
    gas.apply(s, threads);
    expect_own("reordered");
    std::vector<char> keep(s.size(), 1);
    for (std::size_t i = 0; i < s.size(); i += 7) keep[i] = 0;
    s.keep_only(keep);  // as particles leave for another rank
    gas.apply(s, threads);
    expect_own("some gone");
    // The payload of a migrating particle or a ghost carries them too.
    System other;
    other.push(s.particle(3));
    EXPECT_EQ(other.drag_coefficient[0], s.drag_coefficient[3]);
    EXPECT_TRUE(other.fluid_velocity[0] == s.fluid_velocity[3]);
    EXPECT_TRUE(other.explicit_force[0] == s.explicit_force[3]);
    gas.couple(s, test::context(box, 1e-4 * threads, 1e-4));
    record();
    gas.apply(s, threads);
    expect_own("coupled again");
  }
}

}  // namespace
}  // namespace gd::sim
