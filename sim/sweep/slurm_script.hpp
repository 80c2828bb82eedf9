#pragma once
// `sim sweep --slurm`: DIR/sweep.slurm, an sbatch job array with one task per job of the
// manifest. Task K runs `sim sweep --run-job DIR K`, which does what the local runner does for
// one job: nothing when it is done, `sim run --resume` when it was interrupted, else `sim run`.
// Resubmitting the same script after a time limit or a node failure continues the sweep.
#include <filesystem>
#include <string>

#include "sim/sweep/sweep_runner.hpp"

namespace gd::sim::sweep {

struct SlurmOptions {
  std::filesystem::path sim;  // absolute path of the sim binary the tasks run
  int max_parallel = 0;       // `%max` of the array (0: no limit)
  int cpus_per_task = 1;
  std::string time;      // --time (empty: the partition's default)
  int ntasks = 1;        // --ntasks: MPI ranks per task
  std::string launcher;  // passed to --run-job (e.g. srun): each job runs under it
};

// Slurm's --time formats: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S. Throws a UsageError otherwise.
void check_slurm_time(const std::string& t);
std::string slurm_script(const std::filesystem::path& dir, const Manifest& m,
                         const SlurmOptions& opt);
// Writes DIR/sweep.slurm atomically; returns its path.
std::filesystem::path write_slurm_script(const std::filesystem::path& dir, const Manifest& m,
                                         const SlurmOptions& opt);
// A word quoted for bash ('...').
std::string shell_quote(const std::string& s);

}  // namespace gd::sim::sweep
