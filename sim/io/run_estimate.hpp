#pragma once
// `sim check`'s forecast of a run (docs/run-estimate.md): the particle count, the DEM and gas
// cells, steps, snapshots and the run file's size, the memory from the data structures' sizes,
// and the wall time on this machine from a calibration (a short DEM and gas run on a small bed
// here, cached per CPU model, thread count and build in the cache folder) scaled by
// particle-steps and gas couplings × (particles, cells).
#include <array>
#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "sim/io/umf_cache.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

// Bump when the calibration bed or what it measures changes, or the code it times gets faster
// (2: the multigrid pressure preconditioner; 3: fixed per-step costs, a bed 8× wider; 4: the
// CPU share it got, rates from CPU time when other work ran).
inline constexpr int kCalibrationVersion = 4;

struct MachineCalibration {
  std::string cpu;  // /proc/cpuinfo model name
  int threads = 1;
  // Time = fixed part + particles × per-particle part (+ cells × per-cell part): the fixed
  // part is what a step costs whatever the bed (threads meeting, the loop's bookkeeping), which
  // dominates small beds and would otherwise be spread over their few particles.
  double dem_s_per_step = 0;               // DEM step, fixed
  double dem_s_per_particle_step = 0;      // DEM step, contacts and walls
  double gas_s_per_coupling = 0;           // a coupling, fixed
  double gas_s_per_particle_coupling = 0;  // void fraction, drag, force hand-back
  double gas_s_per_cell_coupling = 0;      // the VANS solve per cell
  double baseline_rss_bytes = 0;           // the process, libraries and threads, no run arrays
  double seconds = 0;                      // how long the calibration took
  double load_average = 0;                 // 1-minute load when calibrated (shared machines)
  // CPU seconds it got per wall second and thread: about 1 alone on its cores, less while other
  // work ran. A busy calibration takes its rates from CPU time and is not cached as the machine's.
  double cpu_share = 1;
  bool busy() const { return cpu_share < 0.8; }
  bool from_cache = false;
  std::filesystem::path file;  // the cache entry ("" = not cached)
};

// Reads the cached calibration for this CPU, thread count and build, or measures it (about a
// second) and caches it unless cache_dir is empty. A damaged entry is measured again.
MachineCalibration calibrate_machine(const std::filesystem::path& cache_dir, bool quiet);

struct MemoryEstimate {
  double baseline = 0, particles = 0, neighbours = 0, gas = 0, snapshot_buffers = 0;
  double written_snapshots = 0;  // what stays resident of the snapshots written (measured)
  double total() const {
    return baseline + particles + neighbours + gas + snapshot_buffers + written_snapshots;
  }
};

struct RunEstimate {
  std::size_t particles = 0;
  std::string particles_from;       // "cached packing", "lattice", ..., "packing spec (±10 %)"
  bool packing_to_prepare = false;  // a pour packing that is not cached yet
  std::array<int, 3> dem_cells{};   // the neighbour search's cells over the bed
  std::array<int, 3> gas_cells{};   // 0 without gas
  double pairs_per_particle = 0;    // neighbour-list entries per particle (half list)
  long steps = 0, snapshots = 0, couplings = 0;
  double run_file_bytes = 0;  // snapshot arrays uncompressed with HDF5's overhead: at most
  MemoryEstimate memory;
  double run_seconds = 0;    // stepping, snapshots included
  double sweep_seconds = 0;  // the Umf sweep when gas.Umf = "measure" will be measured
  double uncertainty = 0;    // relative, of run_seconds + sweep_seconds
  double load_average = 0;   // 1-minute load now
  int cores = 1;
  MachineCalibration calibration;
};

RunEstimate estimate_run(const Scenario& sc, const std::filesystem::path& packing_cache_dir,
                         const UmfRecord& umf, const MachineCalibration& cal);
nlohmann::json estimate_json(const RunEstimate& e);
// A few lines for a person: "≈ 3.1 h (±40 %) on 2 threads of AMD EPYC ...", memory, file size.
std::string describe_estimate(const RunEstimate& e);

// Peak resident memory of this process so far (VmHWM) and the current one (VmRSS) [bytes].
double peak_rss_bytes();
double current_rss_bytes();

}  // namespace gd::sim
