// Gas share of the step time: a bed of bulk particles (TABLE I) 480 mm tall and 10 mm thick in
// the paper's 600 mm tall box, W wide, with the VANS gas at U (the paper's 5 mm cells, coupling
// every 10th step), timed against the same bed without gas. Prints per width the particle
// count, DEM-only and CFD-DEM particle-steps/s, and the gas solve + coupling share of the
// CFD-DEM step (median of the repeats). The paper's bed (W = 400 mm, 470k particles) is too
// slow for a quick run: time smaller widths and extrapolate (bench/RESULTS.md says how).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "sim/coupled/simulation.hpp"
#include "sim/gas/vans_gas.hpp"
#include "sim/scene/lattice.hpp"

namespace {

using namespace gd::sim;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Simulation bed(double W, double bed_h, double spacing, bool gas, double U) {
  const Box box{W, 0.600, 0.010};
  const double d = 1.7e-3;
  Random rng(7);
  LatticeSpec spec;
  spec.lo = {0.55 * d, 0.55 * d, 0.55 * d};
  spec.hi = {W - 0.55 * d, bed_h, box.thickness - 0.55 * d};
  spec.spacing = spacing * d;
  spec.jitter = 0.015 * d;
  System s;
  for (const Vec3& p : jittered_lattice(spec, rng)) s.add(p, d / 2, 2500, 0);
  DemSettings ds;
  ds.dt = 1e-5;
  ds.box = box;
  ds.skin = 0.34e-3;
  std::unique_ptr<GasCoupling> g;
  if (gas) {
    GasSettings gs;
    gs.model = "vans";
    gs.U = U;
    g = std::make_unique<VansGas>(gs, box, ds.dt);
  }
  return Simulation(std::move(s),
                    Materials({{"bulk", d, 2500, 5e6, 0.2, 0.88, 0.47}}, 0, Mixing::Min, {}),
                    WallSet::box(box, true), ds, std::move(g));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gas share of the CFD-DEM step time"};
  std::vector<double> widths{0.040, 0.080};
  double bed_h = 0.480, U = 1.0, spacing = 1.0;
  int steps = 300, settle = 200, repeat = 3, threads = 2;
  app.add_option("--widths", widths, "bed widths [m] (multiples of 5 mm)")->delimiter(',');
  app.add_option("--bed-height", bed_h, "[m]");
  app.add_option("--spacing", spacing,
                 "lattice spacing in diameters: 1.0 touches, so the bed carries its weight through "
                 "contacts as a packed bed does; 1.04 leaves no contacts (the DEM then costs a "
                 "fraction of a packed bed's)");
  app.add_option("--U", U, "superficial gas velocity [m/s]");
  app.add_option("--steps", steps, "timed DEM steps per run");
  app.add_option("--settle", settle, "untimed steps first");
  app.add_option("--repeat", repeat, "timed runs (median)");
  app.add_option("--threads", threads, "OpenMP threads");
  CLI11_PARSE(app, argc, argv);
  omp_set_num_threads(threads);
  for (const double W : widths) {
    std::vector<double> dem_rate, gas_rate, share, gas_ms;
    int cg_iterations = 0;
    std::size_t n = 0;
    for (int rep = 0; rep < repeat; ++rep)
      for (const bool gas : {false, true}) {
        Simulation sim = bed(W, bed_h, spacing, gas, U);
        sim.settings().min_particles_per_thread = 2000;
        sim.run(settle);
        sim.reset_phase_times();
        const auto t0 = std::chrono::steady_clock::now();
        sim.run(steps);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        n = sim.system().size();
        const double rate = static_cast<double>(n) * steps / wall;
        if (gas) {
          gas_rate.push_back(rate);
          share.push_back(sim.phase_times().gas / sim.phase_times().total());
          gas_ms.push_back(1e3 * sim.phase_times().gas / (steps / sim.gas().interval()));
          cg_iterations = sim.gas().status().iterations;
        } else {
          dem_rate.push_back(rate);
        }
      }
    std::printf(
        "width_m=%.3f particles=%zu cells=%d threads=%d dem_particle_steps_per_s=%.4g "
        "cfd_dem_particle_steps_per_s=%.4g gas_share=%.4f gas_ms_per_coupling=%.3f "
        "cg_iterations=%d\n",
        W, n, static_cast<int>(std::lround(W / 0.005)) * 120 * 2, threads, median(dem_rate),
        median(gas_rate), median(share), median(gas_ms), cg_iterations);
    std::fflush(stdout);
  }
}
