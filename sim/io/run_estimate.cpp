#include "sim/io/run_estimate.hpp"

#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/content_hash.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/version.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/gas/gas_grid.hpp"
#include "sim/scene/packing.hpp"
#include "sim/scene/simulation_builder.hpp"

namespace gd::sim {

namespace fs = std::filesystem;

namespace {

// Solid fraction of a poured bed between walls a few diameters apart: the `ci` and `demo` beds
// settle at ε 0.49 and 0.45 (bench/RESULTS.md), so 0.53 is within ±10 % of both.
constexpr double kPouredSolidFraction = 0.53;

// Bytes per item of the run's arrays (sim/dem, sim/gas): see docs/run-estimate.md for the sums.
// System: x, v, omega, f, torque (5 × 24) + radius, mass, 1/m, 1/I (4 × 8) + type, id; its fluid
// terms (f_fluid and the frozen drag coefficient, fluid velocity and explicit force) are held
// only with the gas (kGasParticleBytes).
constexpr double kSystemBytes = 5 * 24 + 4 * 8 + 2 * 4;
// Neighbour list per particle (offset, x_ref, t_offset, wall offsets) and the cell search's
// cell and order arrays, plus ContactStats (fn sum, coordination) and the permutation scratch of
// a rebuild (one array at a time, 24 B).
constexpr double kPerParticleSearchBytes = 4 + 24 + 4 + 4 + 4 + 4 + 8 + 4 + 24;
// Per neighbour-list entry: partner, owner, ξ history, touching flag, transposed slot.
constexpr double kPairBytes = 4 + 4 + 24 + 1 + 4;
// What a run holds beyond `sim check`'s own resident size: HDF5's free lists and the chunk
// caches of the open segment and checkpoint files, the progress and signal machinery. Measured:
// a `ci` run (968 particles) peaks 3.7 MB above the check's resident size plus its arrays.
constexpr double kRunOverheadBytes = 3.7e6;
// HDF5 per snapshot group (9 datasets with their units attributes) and per file (the stored
// scenario, provenance, particle constants' headers, the index), measured on the `ci` run.
constexpr double kSnapshotOverheadBytes = 7e3;
constexpr double kFileOverheadBytes = 64e3;
// The share of a snapshot's bytes that stays resident per snapshot written (see estimate_run).
constexpr double kWrittenSnapshotResidentFraction = 0.5;
// Gas per cell: the solver's ε (3 arrays), Ksl, Us, face velocities and their scratch (12
// doubles), p, the blend's previous and next ε, Ksl and Us (10 doubles), the 7-point matrix
// (row-major CSR: 7 × 12 B) with its incomplete-Cholesky factor (about as large) and the CG
// vectors (6 doubles).
constexpr double kGasCellBytes = (3 + 1 + 3 + 12 + 1 + 10) * 8 + 2 * 7 * 12 + 6 * 8;
// Gas per particle: divided void fraction (8 cells × (4 + 8) B + count), and the System's fluid
// terms (f_fluid, drag coefficient, fluid velocity, explicit force: 24 + 8 + 2 × 24).
constexpr double kGasParticleBytes = 1 + 8 * 12 + 24 + 8 + 2 * 24;
// The run file's /restart state (a checkpoint's content, in double precision): per particle x, v,
// omega, f, torque, f_fluid, x_ref (7 × 24 B), radius, type and id; with the gas its frozen drag
// coefficient, fluid velocity and explicit force, and per cell its 23 saved fields; per contact
// history entry its pair and ξ.
constexpr double kRestartParticleBytes = 7 * 24 + 8 + 4 + 4;
constexpr double kRestartGasParticleBytes = 8 + 2 * 24;
constexpr double kRestartGasCellBytes = 23 * 8;
constexpr double kRestartHistoryBytes = 4 + 4 + 24;
// Per snapshot, per particle: x, v, omega (3 × 12 B as float32), coordination, normal force.
constexpr double kSnapshotParticleBytes = 36 + 4 + 4;
constexpr double kSnapshotGasParticleBytes = 12;      // drag
constexpr double kSnapshotGasCellBytes = 4 + 12 + 4;  // ε, superficial velocity, p

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      if (c != std::string::npos) return line.substr(line.find_first_not_of(" \t", c + 1));
    }
  return "unknown CPU";
}

double status_kib(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string f = std::string(field) + ":";
  while (std::getline(in, line))
    if (line.rfind(f, 0) == 0) return std::stod(line.substr(f.size())) * 1024.0;
  return 0;
}

double load_average() {
  double l[1] = {0};
  return getloadavg(l, 1) == 1 ? l[0] : 0.0;
}

// The calibration beds: a touching simple-cubic lattice of TABLE I bulk particles 24 mm deep
// in a box `width` wide (40 mm: about 1,600; 320 mm: about 12,800) and 10 mm thick, no droplet;
// with gas, 5 mm cells and a box `height` tall. Two widths separate what a step costs whatever
// the bed from what each particle costs; two heights the per-cell from the per-particle cost of
// a coupling.
Scenario calibration_scenario(bool gas, double width, double height) {
  std::ostringstream t;
  t << "[run]\nduration = 0.01\ndt = 1e-5\n"
    << "[box]\nwidth = " << width << "\nheight = " << height << "\nthickness = 0.010\n"
    << "[packing]\nmethod = \"lattice\"\nheight = 0.024\nlattice_spacing = 1.0\n"
    << "lattice_jitter = 0.0\n[droplet]\nenabled = false\n";
  if (gas) t << "[gas]\nmodel = \"vans\"\nU = 0.8\ncell_size = 0.005\n";
  return parse_scenario(t.str(), "(calibration bed)");
}

struct Timing {
  double per_step = 0;
  std::size_t particles = 0;
  long cells = 0;
  int interval = 1;
  double wall = 0, cpu = 0;  // all passes: wall seconds and the process's CPU seconds
};

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Seconds per step after a warm-up (the first steps build the lists and touch the memory), on an
// idle machine: each pass counts the smaller of its wall time and its CPU time per thread, so a
// pass that other work kept from its cores is charged for the time it did get (threads waiting
// at a barrier spin, so an idle pass's CPU time per thread is its wall time). Best of two.
Timing time_steps(const Scenario& sc, long steps) {
  Packing p = prepare_packing(sc, {{}, true});
  Simulation sim =
      build_simulation(sc, system_from_packing(std::move(p.particles), sc), std::move(p.history));
  sim.setup();
  Timing t;
  t.particles = sim.system().size();
  t.interval = sc.gas.model == "none" ? 1
                                      : (sc.gas.coupling_interval > 0
                                             ? sc.gas.coupling_interval
                                             : static_cast<int>(std::lround(sc.gas.dt / sc.dt)));
  if (sc.gas.model != "none") {
    const GasGrid g =
        grid_covering(sc.box.width, sc.box.height, sc.box.thickness, sc.gas.cell_size);
    t.cells = static_cast<long>(g.nx) * g.ny * g.nz;
  }
  sim.run(steps / 4);
  const double threads = omp_get_max_threads();
  double best = 1e300;
  for (int pass = 0; pass < 2; ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_seconds();
    sim.run(steps);
    const double cpu = process_cpu_seconds() - c0;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.wall += wall;
    t.cpu += cpu;
    best = std::min(best, std::min(wall, cpu / threads));
  }
  t.per_step = best / static_cast<double>(steps);
  return t;
}

MachineCalibration measure_calibration() {
  MachineCalibration c;
  c.cpu = cpu_model();
  c.threads = omp_get_max_threads();
  const auto t0 = std::chrono::steady_clock::now();
  const Timing d1 = time_steps(calibration_scenario(false, 0.04, 0.03), 200);
  const Timing d2 = time_steps(calibration_scenario(false, 0.32, 0.03), 100);
  const Timing g1 = time_steps(calibration_scenario(true, 0.04, 0.03), 200);
  const Timing g2 = time_steps(calibration_scenario(true, 0.04, 0.09), 200);
  const Timing g3 = time_steps(calibration_scenario(true, 0.32, 0.03), 100);
  const double n1 = static_cast<double>(d1.particles), n2 = static_cast<double>(d2.particles);
  // DEM: t = a + n b from the two widths. Timing noise can make one part negative: then the
  // other carries the whole cost.
  double b = (d2.per_step - d1.per_step) / (n2 - n1), a = d1.per_step - n1 * b;
  if (b <= 0) {
    a = 0;
    b = d2.per_step / n2;
  } else if (a < 0) {
    a = 0;
    b = d2.per_step / n2;
  }
  c.dem_s_per_step = a;
  c.dem_s_per_particle_step = b;
  // Gas cost per coupling, e = A + N B + C Cc: the two heights (same N) give Cc, the two widths
  // then B and A.
  const auto extra = [](const Timing& g, const Timing& d) {
    return std::max(0.0, (g.per_step - d.per_step) * g.interval);
  };
  const double e1 = extra(g1, d1), e2 = extra(g2, d1), e3 = extra(g3, d2);
  double cell = std::max(0.0, (e2 - e1) / static_cast<double>(g2.cells - g1.cells));
  const double r1 = e1 - static_cast<double>(g1.cells) * cell;
  const double r3 = e3 - static_cast<double>(g3.cells) * cell;
  double part = (r3 - r1) / (static_cast<double>(g3.particles) - static_cast<double>(g1.particles));
  double fixed = r1 - static_cast<double>(g1.particles) * part;
  if (part <= 0 || fixed < 0) {
    fixed = 0;
    part = std::max(0.0, r3) / static_cast<double>(g3.particles);
  }
  c.gas_s_per_coupling = fixed;
  c.gas_s_per_particle_coupling = part;
  c.gas_s_per_cell_coupling = cell;
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double wall = 0, cpu = 0;
  for (const Timing* t : {&d1, &d2, &g1, &g2, &g3}) wall += t->wall, cpu += t->cpu;
  c.cpu_share = wall > 0 ? cpu / (wall * c.threads) : 1.0;
  // The calibration's own arrays are gone; what stays resident is the process itself.
  c.baseline_rss_bytes = current_rss_bytes();
  c.load_average = load_average();
  return c;
}

std::string calibration_key(const std::string& cpu, int threads) {
  std::ostringstream k;
  k << "granudrop calibration " << kCalibrationVersion << "\ncpu " << cpu << "\nthreads " << threads
    << "\nbuild " << gd::version() << "\n";
  return k.str();
}

bool read_calibration(const fs::path& file, const std::string& key, MachineCalibration& c) {
  std::ifstream in(file);
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.at("key").get<std::string>() != key) return false;
    c.dem_s_per_step = j.at("dem_s_per_step").get<double>();
    c.dem_s_per_particle_step = j.at("dem_s_per_particle_step").get<double>();
    c.gas_s_per_coupling = j.at("gas_s_per_coupling").get<double>();
    c.gas_s_per_particle_coupling = j.at("gas_s_per_particle_coupling").get<double>();
    c.gas_s_per_cell_coupling = j.at("gas_s_per_cell_coupling").get<double>();
    c.baseline_rss_bytes = j.at("baseline_rss_bytes").get<double>();
    c.seconds = j.at("seconds").get<double>();
    c.load_average = j.at("load_average").get<double>();
    c.cpu_share = j.at("cpu_share").get<double>();
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  for (const double v : {c.dem_s_per_step, c.gas_s_per_coupling, c.gas_s_per_particle_coupling,
                         c.gas_s_per_cell_coupling})
    if (!(v >= 0 && std::isfinite(v))) return false;
  return c.dem_s_per_particle_step > 0 && std::isfinite(c.dem_s_per_particle_step) &&
         c.baseline_rss_bytes > 0 && std::isfinite(c.baseline_rss_bytes);
}

std::string human_bytes(double b) {
  char s[32];
  if (b >= 1e9)
    std::snprintf(s, sizeof s, "%.2f GB", b / 1e9);
  else if (b >= 1e6)
    std::snprintf(s, sizeof s, "%.1f MB", b / 1e6);
  else
    std::snprintf(s, sizeof s, "%.0f kB", b / 1e3);
  return s;
}

std::string human_seconds(double t) {
  char s[32];
  if (t >= 2 * 3600)
    std::snprintf(s, sizeof s, "%.1f h", t / 3600);
  else if (t >= 120)
    std::snprintf(s, sizeof s, "%.1f min", t / 60);
  else
    std::snprintf(s, sizeof s, "%.2g s", t);
  return s;
}

double sphere_volume(double d) {
  return std::numbers::pi / 6 * d * d * d;
}

// The particle count and where it came from, without preparing a pour packing.
std::size_t count_particles(const Scenario& sc, const fs::path& cache_dir, std::string& from,
                            bool& to_prepare) {
  to_prepare = false;
  if (sc.packing.method != PackingMethod::Pour) {
    static constexpr const char* kNames[] = {"", "lattice", "particles list", "packing file"};
    from = kNames[static_cast<int>(sc.packing.method)];
    return prepare_packing(sc, {{}, true}).particles.size();
  }
  if (sc.packing.cache && !cache_dir.empty()) {
    const fs::path f = packing_cache_file(sc, cache_dir);
    if (fs::exists(f)) {
      try {
        const H5Reader r(f);
        if (r.has_attribute("/", "packing_key") &&
            r.string_attribute("/", "packing_key") == packing_key(sc) &&
            r.has_attribute("/", "particles")) {
          from = "cached packing";
          return static_cast<std::size_t>(r.number_attribute("/", "particles"));
        }
      } catch (const Error&) {
        // An unreadable entry is prepared afresh by the run; count as for a new one.
      }
    }
  }
  to_prepare = true;
  from = "packing spec (solid fraction 0.53, ±10 %)";
  const ParticleType& bulk = sc.types[static_cast<std::size_t>(sc.packing.bulk_type)];
  double bed = sc.box.width * sc.packing.height * sc.box.thickness;
  double n = 0;
  if (sc.droplet.enabled) {
    const double v = sc.droplet.size * sc.droplet.size * sc.box.thickness;
    bed -= v;
    n += kPouredSolidFraction * v /
         sphere_volume(sc.types[static_cast<std::size_t>(sc.droplet.type)].diameter);
  }
  n += kPouredSolidFraction * bed / sphere_volume(bulk.diameter);
  return static_cast<std::size_t>(std::lround(n));
}

}  // namespace

double peak_rss_bytes() {
  return status_kib("VmHWM");
}

double current_rss_bytes() {
  return status_kib("VmRSS");
}

MachineCalibration calibrate_machine(const fs::path& cache_dir, bool quiet) {
  const std::string cpu = cpu_model();
  const int threads = omp_get_max_threads();
  const std::string key = calibration_key(cpu, threads);
  // Named by CPU and thread count only: a new build replaces its entry instead of adding one.
  char name[48];
  std::snprintf(name, sizeof name, "calibration-%016llx.json",
                static_cast<unsigned long long>(fnv1a64(cpu + "\n" + std::to_string(threads))));
  const fs::path file = cache_dir.empty() ? fs::path() : cache_dir / name;
  MachineCalibration c;
  c.cpu = cpu;
  c.threads = threads;
  if (!file.empty() && fs::exists(file)) {
    if (read_calibration(file, key, c)) {
      c.from_cache = true;
      c.file = file;
      return c;
    }
    if (!quiet)
      std::cerr << "sim: " << file.string()
                << ": calibration of another build or damaged; measuring it again\n";
  }
  if (!quiet) std::cerr << "sim: calibrating this machine (" << threads << " threads)...\n";
  c = measure_calibration();
  if (c.busy()) {
    if (!quiet)
      std::fprintf(stderr,
                   "sim: the calibration got %.0f %% of its %d thread%s' time (other work is "
                   "running): rates taken from its CPU time, and not cached\n",
                   100 * c.cpu_share, threads, threads > 1 ? "s" : "");
  } else if (!file.empty()) {
    nlohmann::json j;
    j["key"] = key;
    j["cpu"] = c.cpu;
    j["threads"] = c.threads;
    j["dem_s_per_step"] = c.dem_s_per_step;
    j["dem_s_per_particle_step"] = c.dem_s_per_particle_step;
    j["gas_s_per_coupling"] = c.gas_s_per_coupling;
    j["gas_s_per_particle_coupling"] = c.gas_s_per_particle_coupling;
    j["gas_s_per_cell_coupling"] = c.gas_s_per_cell_coupling;
    j["baseline_rss_bytes"] = c.baseline_rss_bytes;
    j["seconds"] = c.seconds;
    j["load_average"] = c.load_average;
    j["cpu_share"] = c.cpu_share;
    try {
      fs::create_directories(cache_dir);
      AtomicPath out(file);
      write_file_checked(out.partial(), j.dump(2) + "\n", file.string());
      out.commit();
      c.file = file;
    } catch (const Error& e) {
      std::cerr << "sim: warning: " << e.what() << " (the calibration is not cached)\n";
    } catch (const fs::filesystem_error& e) {
      std::cerr << "sim: warning: " << cache_dir.string() << ": " << e.code().message()
                << " (the calibration is not cached)\n";
    }
  }
  return c;
}

RunEstimate estimate_run(const Scenario& sc, const fs::path& packing_cache_dir,
                         const UmfRecord& umf, const MachineCalibration& cal) {
  RunEstimate e;
  e.calibration = cal;
  e.load_average = load_average();
  e.cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  e.particles = count_particles(sc, packing_cache_dir, e.particles_from, e.packing_to_prepare);
  const double n = static_cast<double>(e.particles);
  double d_max = 0;
  for (const auto& t : sc.types) d_max = std::max(d_max, t.diameter);
  const double d_bulk = sc.types[static_cast<std::size_t>(sc.packing.bulk_type)].diameter;
  // Cells of edge 2 R_max + skin over the particles' extent (sim/dem/cell_verlet_search.cpp).
  const double cell = d_max + sc.skin;
  const auto cells = [&](double extent) {
    return static_cast<int>(std::max(1.0, std::floor(std::max(0.0, extent) / cell) + 1));
  };
  e.dem_cells = {cells(sc.box.width - d_bulk), cells(sc.packing.height - d_bulk),
                 cells(sc.box.thickness - d_bulk)};
  // Half-list entries per particle: the centres within d + skin at the bed's solid fraction,
  // 8 φ ((d + skin) / d)³, halved.
  const double rc = (d_bulk + sc.skin) / d_bulk;
  e.pairs_per_particle = 0.5 * 8 * kPouredSolidFraction * rc * rc * rc;
  const bool gas = sc.gas.model != "none";
  double gas_cells = 0;
  int interval = 1;
  if (gas) {
    const GasGrid g =
        grid_covering(sc.box.width, sc.box.height, sc.box.thickness, sc.gas.cell_size);
    e.gas_cells = {g.nx, g.ny, g.nz};
    gas_cells = static_cast<double>(g.nx) * g.ny * g.nz;
    interval = sc.gas.coupling_interval > 0 ? sc.gas.coupling_interval
                                            : static_cast<int>(std::lround(sc.gas.dt / sc.dt));
  }
  e.steps = sc.steps;
  const long every = std::max(1L, sc.output.snapshot_every);
  e.snapshots = 1 + sc.steps / every + (sc.steps % every != 0 ? 1 : 0);
  e.couplings = gas ? sc.steps / interval : 0;

  const double prec = sc.output.double_precision ? 2.0 : 1.0;
  double per_snap = n * kSnapshotParticleBytes * prec;
  if (gas) per_snap += (n * kSnapshotGasParticleBytes + gas_cells * kSnapshotGasCellBytes) * prec;
  // Contacts: about half the list's entries touch, 8 B of pair ids and the force each.
  if (sc.output.contacts) per_snap += n * 0.5 * e.pairs_per_particle * (8 + 4 * prec);
  // The restart state's histories: at most the touching half of the list's entries.
  const double restart =
      n * (kRestartParticleBytes + 0.5 * e.pairs_per_particle * kRestartHistoryBytes) +
      (gas ? n * kRestartGasParticleBytes + gas_cells * kRestartGasCellBytes : 0.0);
  e.run_file_bytes = static_cast<double>(e.snapshots) * (per_snap + kSnapshotOverheadBytes) +
                     n * (8 + 8 + 4) + restart + kFileOverheadBytes;

  MemoryEstimate& m = e.memory;
  m.baseline = cal.baseline_rss_bytes + kRunOverheadBytes;
  m.particles = n * (kSystemBytes + kPerParticleSearchBytes);
  m.neighbours = n * e.pairs_per_particle * kPairBytes;
  m.gas = gas ? gas_cells * kGasCellBytes + n * kGasParticleBytes : 0;
  // Snapshots and checkpoints are written one array at a time: the array converted (to float,
  // in id order) and HDF5's filter buffer for it, 2 × 24 B per particle at most; the gas fields
  // likewise per cell.
  m.snapshot_buffers = n * 2 * 24 + (gas ? gas_cells * 2 * 24 : 0.0);
  // Measured on the `demo` bed (docs/sim-check.md): the resident size grows by half a snapshot's
  // bytes per snapshot in the open segment (until the next checkpoint commits it) and by another
  // half per snapshot of the whole run (the assembly of run.h5 copying every snapshot group).
  const long per_segment = sc.output.checkpoint_every > 0
                               ? std::max(1L, (sc.output.checkpoint_every + every - 1) / every)
                               : e.snapshots;
  m.written_snapshots = kWrittenSnapshotResidentFraction * per_snap *
                        static_cast<double>(std::min(e.snapshots, per_segment) + e.snapshots);

  const double dem_step = cal.dem_s_per_step + n * cal.dem_s_per_particle_step;
  const double gas_coupling = cal.gas_s_per_coupling + n * cal.gas_s_per_particle_coupling +
                              gas_cells * cal.gas_s_per_cell_coupling;
  const double t_dem = static_cast<double>(e.steps) * dem_step;
  const double t_gas = static_cast<double>(e.couplings) * gas_coupling;
  e.run_seconds = t_dem + t_gas;
  double sweep_gas = 0;
  if (umf.source == "will be measured") {
    const double steps = sc.umf.points * std::max(2.0, std::round(sc.umf.relax / sc.dt));
    const double sweep_dem = steps * dem_step;
    sweep_gas = steps / interval * gas_coupling;
    e.sweep_seconds = sweep_dem + sweep_gas;
  }
  // ±40 % on the DEM part (contacts per particle and cache effects differ from the calibration
  // bed), ±60 % on the gas part (CG iterations grow with the grid).
  const double total = e.run_seconds + e.sweep_seconds;
  e.uncertainty =
      total > 0 ? (0.4 * (total - t_gas - sweep_gas) + 0.6 * (t_gas + sweep_gas)) / total : 0.4;
  return e;
}

nlohmann::json estimate_json(const RunEstimate& e) {
  nlohmann::json j;
  j["particles"] = e.particles;
  j["particles_from"] = e.particles_from;
  j["packing_to_prepare"] = e.packing_to_prepare;
  j["dem_cells"] = e.dem_cells;
  j["dem_cell_count"] = static_cast<long>(e.dem_cells[0]) * e.dem_cells[1] * e.dem_cells[2];
  j["gas_cells"] = e.gas_cells;
  j["gas_cell_count"] = static_cast<long>(e.gas_cells[0]) * e.gas_cells[1] * e.gas_cells[2];
  j["neighbour_pairs_per_particle"] = e.pairs_per_particle;
  j["steps"] = e.steps;
  j["snapshots"] = e.snapshots;
  j["gas_couplings"] = e.couplings;
  j["run_file_bytes_max"] = e.run_file_bytes;
  j["memory_bytes"] = {{"baseline", e.memory.baseline},
                       {"particles", e.memory.particles},
                       {"neighbour_list", e.memory.neighbours},
                       {"gas", e.memory.gas},
                       {"snapshot_buffers", e.memory.snapshot_buffers},
                       {"written_snapshots", e.memory.written_snapshots},
                       {"total", e.memory.total()},
                       {"uncertainty", 0.3}};
  j["wall_seconds"] = {{"run", e.run_seconds},
                       {"umf_sweep", e.sweep_seconds},
                       {"total", e.run_seconds + e.sweep_seconds},
                       {"uncertainty", e.uncertainty},
                       {"packing_preparation_included", false},
                       {"idle_machine", true},
                       {"load_average_now", e.load_average},
                       {"cores", e.cores}};
  // What the run costs the machine whatever else runs on it: wall × threads of an idle run.
  j["cpu_seconds"] = {{"run", e.run_seconds * e.calibration.threads},
                      {"umf_sweep", e.sweep_seconds * e.calibration.threads}};
  const MachineCalibration& c = e.calibration;
  j["calibration"] = {{"cpu", c.cpu},
                      {"threads", c.threads},
                      {"dem_s_per_step", c.dem_s_per_step},
                      {"dem_s_per_particle_step", c.dem_s_per_particle_step},
                      {"gas_s_per_coupling", c.gas_s_per_coupling},
                      {"gas_s_per_particle_coupling", c.gas_s_per_particle_coupling},
                      {"gas_s_per_cell_coupling", c.gas_s_per_cell_coupling},
                      {"baseline_rss_bytes", c.baseline_rss_bytes},
                      {"load_average", c.load_average},
                      {"cpu_share", c.cpu_share},
                      {"busy", c.busy()},
                      {"from_cache", c.from_cache},
                      {"file", c.file.string()}};
  return j;
}

std::string describe_estimate(const RunEstimate& e) {
  std::ostringstream s;
  const auto cnt = [](const std::array<int, 3>& a) {
    return std::to_string(a[0]) + " x " + std::to_string(a[1]) + " x " + std::to_string(a[2]);
  };
  s << "sim: " << e.particles << " particles (" << e.particles_from << "), DEM cells "
    << cnt(e.dem_cells);
  if (e.gas_cells[0] > 0) s << ", gas cells " << cnt(e.gas_cells);
  s << "\nsim: " << e.steps << " steps, " << e.snapshots << " snapshots";
  if (e.couplings > 0) s << ", " << e.couplings << " gas couplings";
  s << "; run file at most " << human_bytes(e.run_file_bytes)
    << " (uncompressed; a bed at rest compresses far below)\n";
  s << "sim: memory ≈ " << human_bytes(e.memory.total()) << " (±30 %; "
    << human_bytes(e.memory.baseline) << " of it the process itself)\n";
  char pct[16];
  std::snprintf(pct, sizeof pct, "%.0f", 100 * e.uncertainty);
  s << "sim: wall time ≈ " << human_seconds(e.run_seconds + e.sweep_seconds) << " (±" << pct
    << " %) on " << e.calibration.threads << " thread" << (e.calibration.threads > 1 ? "s" : "")
    << " of " << e.calibration.cpu;
  if (e.sweep_seconds > 0) s << " (" << human_seconds(e.sweep_seconds) << " of it the Umf sweep)";
  if (e.packing_to_prepare) s << ", plus preparing the packing (not cached yet)";
  s << " when the machine is idle\n";
  if (e.calibration.busy()) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "sim: calibrated while other work ran (%.0f %% of its threads' time): the "
                  "rates come from its CPU time, less sure than an idle calibration\n",
                  100 * e.calibration.cpu_share);
    s << b;
  }
  // The rates are this machine's when calibrated; other work on it since slows the run down.
  const double busy = e.load_average / e.cores, then = e.calibration.load_average / e.cores;
  if (busy > 1 && busy > then + 0.25) {
    char b[160];
    std::snprintf(b, sizeof b,
                  "sim: the machine is busier now (load %.1f on %d cores) than when calibrated "
                  "(%.1f): expect longer\n",
                  e.load_average, e.cores, e.calibration.load_average);
    s << b;
  }
  return s.str();
}

}  // namespace gd::sim
