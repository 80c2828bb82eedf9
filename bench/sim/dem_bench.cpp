// DEM throughput: the thin-bed case of ../shared/peers/liggghts_thin_bed.in (jittered simple
// cubic lattice of d = 1.7 mm spheres with TABLE I bulk properties, settled under gravity in a
// walled box, then timed), and the paper-size bed for cost per simulated second and memory.
// Prints `granudrop particle_steps_per_s=<n> threads=<t>` per thread count (median of the
// repeats) for bench/sim/run.
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <sstream>

#include <CLI/CLI.hpp>

#include "core/h5_file.hpp"
#include "core/table_one.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/dem/state_io.hpp"
#include "sim/scene/lattice.hpp"
#include "sim/scene/packing.hpp"
#include "sim/scene/scenario.hpp"

namespace {

using namespace gd::sim;

ParticleType bulk() {
  const auto& t = gd::table_one::kSimulationBulk;  // TABLE I
  return {t.name,          t.diameter_m,  t.density_kg_m3, t.youngs_modulus_pa,
          t.poisson_ratio, t.restitution, t.friction};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

// LIGGGHTS' thin bed, with its z up mapped to our y up: box NX·2.2 mm wide, 10 mm thick, lattice
// points at multiples of 2.2 mm inside [1.1 mm, L − 1.1 mm] × [1.1, NZ·2.2] × [1.1, 8.9] mm,
// each displaced by ±0.22 mm.
Simulation thin_bed(int nx, int nz, std::uint64_t seed) {
  const double L = nx * 2.2e-3;
  Random rng(seed);
  LatticeSpec spec;
  spec.lo = {1.1e-3, 1.1e-3, 1.1e-3};
  spec.hi = {L - 1.1e-3, nz * 2.2e-3, 8.9e-3};
  spec.spacing = 2.2e-3;
  spec.jitter = 0.22e-3;
  spec.origin_aligned = true;
  System s;
  for (const Vec3& p : jittered_lattice(spec, rng)) s.add(p, 0.85e-3, 2500, 0);
  Box box{L, nz * 2.2e-3 * 1.2, 10e-3};
  DemSettings d;
  d.dt = 1e-5;
  d.skin = 0.34e-3;  // `neighbor 0.00034 bin`
  return Simulation(std::move(s), Materials({bulk()}, 0, Mixing::Min, {}), WallSet::box(box, false),
                    d);
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Wall-clock seconds; `cpu` gets the process CPU seconds (all threads) of the same steps.
// The paper's bed size for cost and memory: 400 mm × 10 mm box, 600 mm tall with a lid, TABLE I
// bulk spheres on a dense lattice — six staggered layers across the thickness (1.66 mm apart,
// alternate layers shifted half a pitch in x), hexagonal in the x–y plane at a pitch 0.99995 d
// (so each particle starts in contact with its six neighbours in its layer, overlapping by
// 0.09 µm: about the coordination of a poured bed) — stacked until `count` particles (φ ≈ 0.6,
// as a random packing). main() settles it under gravity for the `--settle` steps, then times
// it vibrated (A = 1 mm, f = 10 Hz) as in the runs. Built in seconds instead of the hour a
// poured packing takes.
Simulation paper_bed(long count) {
  const ParticleType b = bulk();
  const double d = b.diameter, r = 0.5 * d, a = 0.99995 * d, row = a * std::sqrt(3.0) / 2;
  const double W = 0.400, T = 0.010;
  const double dz = (T - d) / 5;
  System s;
  s.reserve(static_cast<std::size_t>(count));
  for (long iy = 0; static_cast<long>(s.size()) < count; ++iy)
    for (int iz = 0; iz < 6 && static_cast<long>(s.size()) < count; ++iz) {
      const double shift = 0.5 * a * ((iy + iz) % 2);
      for (double x = r + shift; x <= W - r && static_cast<long>(s.size()) < count; x += a)
        s.add({x, r + iy * row, r + iz * dz}, r, b.density, 0);
    }
  DemSettings d_set;
  d_set.skin = 0.2 * d;
  return Simulation(std::move(s), Materials({b}, 0, Mixing::Min, {}),
                    WallSet::box({W, 0.600, T}, true), d_set);
}

double time_steps(Simulation& sim, long steps, double* cpu = nullptr) {
  const double c0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  if (cpu) *cpu = cpu_seconds() - c0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double contacts_per_particle(Simulation& sim) {
  const System& s = sim.system();
  const NeighborList& nl = sim.neighbors();
  long c = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(nl.partner[static_cast<std::size_t>(k)]);
      if (norm(s.x[i] - s.x[j]) < s.radius[i] + s.radius[j]) ++c;
    }
  return 2.0 * static_cast<double>(c) / static_cast<double>(s.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_sim_dem: DEM particle-steps per second (thin bed) and the paper-size bed"};
  int nx = 40, nz = 80, repeat = 3;
  long settle = 40000, steps = 5000;
  std::vector<int> threads{1, 2};
  std::uint64_t seed = 15485863;
  app.add_option("--nx", nx, "lattice columns (LIGGGHTS NX)");
  app.add_option("--nz", nz, "lattice layers (LIGGGHTS NZ)");
  app.add_option("--settle", settle, "settling steps before timing");
  app.add_option("--steps", steps, "timed steps per run");
  app.add_option("--repeat", repeat, "timed runs per thread count (median reported)");
  app.add_option("--threads", threads, "thread counts to time")->delimiter(',');
  app.add_option("--seed", seed, "lattice jitter seed");
  std::string scenario, cache_dir;
  long paper = 0;
  std::string state;
  app.add_option("--state", state,
                 "settled state file: read it instead of settling when it exists, else write it");
  app.add_option("--paper", paper,
                 "time the paper-size bed with this many particles (e.g. 470000) instead");
  app.add_option("--scenario", scenario, "time this scenario (from its packing) instead");
  app.add_option("--cache-dir", cache_dir, "packing cache for --scenario");
  CLI11_PARSE(app, argc, argv);

  std::unique_ptr<Simulation> owned;
  if (!scenario.empty()) {
    const Scenario sc = load_scenario(scenario);
    Packing p = prepare_packing(sc, {cache_dir, false});
    owned = std::make_unique<Simulation>(system_from_packing(std::move(p.particles), sc),
                                         sc.materials(), sc.walls(), sc.dem_settings(), nullptr,
                                         std::move(p.history));
  } else if (paper > 0) {
    owned = std::make_unique<Simulation>(paper_bed(paper));
  } else {
    owned = std::make_unique<Simulation>(thin_bed(nx, nz, seed));
  }
  Simulation& sim = *owned;
  const long n = static_cast<long>(sim.system().size());
  omp_set_num_threads(*std::max_element(threads.begin(), threads.end()));
  double t_settle = 0;
  if (!state.empty() && std::filesystem::exists(state)) {
    const gd::H5Reader r(state);
    System s = sorted_by_id(read_system(r, "state", sim.materials(), state));
    const ContactHistory h = read_history(r, "state/history");
    sim.reset_particles(std::move(s), h);
    sim.setup();
    std::printf("# settled state read from %s\n", state.c_str());
  } else {
    sim.setup();
    t_settle = time_steps(sim, settle);
    if (!state.empty()) {
      gd::Provenance prov;
      prov.tool = "bench_sim_dem";
      gd::H5Writer w(state, prov);
      write_system(w, "state", sorted_by_id(sim.system()), false);
      write_history(w, "state/history", sim.history());
      w.commit();
    }
  }
  if (paper > 0) sim.settings().vibration = {1e-3, 10, 0};
  std::printf(
      "# %ld particles, settled %ld steps in %.1f s; %.2f contacts/particle, "
      "%.2f half-list neighbours/particle, %ld list builds\n",
      n, settle, t_settle, contacts_per_particle(sim),
      static_cast<double>(sim.neighbors().pair_count()) / static_cast<double>(n),
      sim.neighbors().builds);
  for (int t : threads) {
    if (repeat <= 0) break;  // settle (and --state) only
    omp_set_num_threads(t);
    std::vector<double> rates;
    for (int r = 0; r < repeat; ++r) {
      sim.reset_phase_times();
      const long builds0 = sim.neighbors().builds;
      if (r == 0)
        std::printf(
            "# %.2f pair slots, %.2f wall slots per particle\n",
            static_cast<double>(sim.neighbors().pair_count()) / static_cast<double>(n),
            static_cast<double>(sim.neighbors().wall_index.size()) / static_cast<double>(n));
      double cpu = 0;
      const double sec = time_steps(sim, steps, &cpu);
      const double ps = static_cast<double>(n) * static_cast<double>(steps);
      rates.push_back(ps / sec);
      const PhaseTimes& pt = sim.phase_times();
      std::printf(
          "# run %d threads=%d: %.4g particle-steps/s, %.4g per CPU-second (ns/particle-step: "
          "integrate %.1f, neighbors %.1f, contacts %.1f, body %.1f; %ld builds)\n",
          r, t, rates.back(), ps / cpu, 1e9 * pt.integrate / ps, 1e9 * pt.neighbors / ps,
          1e9 * pt.contacts / ps, 1e9 * pt.body / ps, sim.neighbors().builds - builds0);
    }
    std::printf("granudrop particle_steps_per_s=%.4g threads=%d\n", median(rates), t);
    if (paper > 0)
      std::printf("paper_bed particles=%ld seconds_per_simulated_second=%.4g threads=%d\n", n,
                  static_cast<double>(n) / median(rates) / sim.settings().dt, t);
  }
  std::printf("# peak RSS %.1f MiB\n", peak_rss_bytes() / 1048576.0);
  std::printf("peak_rss_bytes_per_particle=%.0f simulation_bytes_per_particle=%.0f\n",
              peak_rss_bytes() / static_cast<double>(n),
              static_cast<double>(sim.bytes()) / static_cast<double>(n));
  return 0;
}
