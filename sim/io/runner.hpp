#pragma once
// `sim run`: a scenario from its packing to the assembled run file, with snapshots every
// output.snapshot_interval, checkpoints every output.checkpoint_interval and on SIGINT/SIGTERM,
// and resumption of an interrupted run (sim/io/run_store.hpp).
#include <filesystem>
#include <functional>

#include "core/provenance.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/parallel/communicator.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

struct RunOptions {
  std::filesystem::path output;     // run.h5
  std::filesystem::path cache_dir;  // prepared packings ("" = no cache)
  bool quiet = false;
  Provenance provenance;
  // Called after setup and after every step (`sim run --render` watches the run through it).
  std::function<void(const Simulation&)> on_step;
  // The ranks the run is decomposed over (docs/parallel.md); rank 0 alone writes files.
  Communicator comm;
  // Outputs that land with the run file or not at all (`sim run --render c.avi --truth t.h5`):
  // the run file and its XDMF sidecar join this set, `before_commit` writes the others into it
  // once the stepping is done, and the set is committed before the parts are removed. A failure
  // there lands nothing and keeps the checkpoints. Null: the run's own set.
  std::shared_ptr<OutputSet> outputs;
  std::function<void()> before_commit;
  // resume_run: the simulated time [s] to continue to (0: the run's own duration). Extends an
  // interrupted run, or a complete one from its run file's /restart state; the snapshots are
  // those of one run of that duration (bit for bit), plus the complete run's last one when its
  // duration was not a multiple of output.snapshot_interval.
  double until = 0;
};

struct RunReport {
  bool completed = false;
  int signal = 0;  // the signal that interrupted the run
  long step = 0;
  double time = 0;
  long snapshots = 0;
  std::size_t particles = 0;  // over all ranks
  double wall_seconds = 0;    // stepping only
  double particle_steps_per_s = 0;
  bool packing_from_cache = false;
  int ranks = 1;
  double gas_seconds = 0;     // of the stepping, in the gas coupling (the most of any rank)
  long migrations = 0;        // particles that changed rank at rebuilds (several ranks)
  long ghosts = 0;            // ghost copies held over all ranks at the end (the halo volume)
  int columns = 1, rows = 1;  // the decomposition's grid of blocks
};

RunReport run_scenario(const Scenario& sc, const RunOptions& opt);
// Continues the interrupted run whose output is opt.output, or with opt.until the complete one.
RunReport resume_run(const RunOptions& opt);

}  // namespace gd::sim
