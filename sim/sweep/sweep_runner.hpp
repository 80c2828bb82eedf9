#pragma once
// `sim sweep`: the sweep folder and its jobs (docs/sweep.md).
//   DIR/manifest.json           the sweep file's hash and every job (name, overrides, seed, paths)
//   DIR/jobs/<job>/scenario.toml  a complete scenario; `sim run` accepts it alone
//   DIR/jobs/<job>/run.h5         when the job is done (run.h5.parts/ while it runs or when
//                                 interrupted, as `sim run` keeps it)
//   DIR/jobs/<job>/log.txt        the job's `sim run` output, one header line per attempt
//   DIR/jobs/<job>/failed         the outcome of a failed attempt (removed by the next one)
//   DIR/sweep.slurm, DIR/slurm/   the Slurm array script and its logs (--slurm)
// Jobs run as subprocesses of this very binary (/proc/self/exe run ...), so the sweep sees a
// job only as a user does: its files, its lock, its exit status.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/provenance.hpp"
#include "sim/sweep/sweep_spec.hpp"

namespace gd::sim::sweep {

struct ManifestJob {
  std::size_t index = 0;
  std::string name;
  std::vector<std::string> overrides;
  std::uint64_t seed = 0;
  std::filesystem::path scenario, output, log;  // relative to DIR
  double dt = 0, duration = 0;
};

struct Manifest {
  std::string hash, name, sweep_file;
  std::vector<ManifestJob> jobs;
};

// Creates DIR for the sweep (a new or empty folder, atomically: all of it or nothing), or finds
// the earlier DIR of the same sweep file and checks that its jobs are the ones `spec` gives;
// anything else is refused, naming DIR.
Manifest prepare_sweep_dir(const Spec& spec, const std::filesystem::path& dir,
                           const Provenance& prov);
Manifest read_manifest(const std::filesystem::path& dir);

enum class State { Done, Interrupted, Running, Pending, Failed };

struct JobStatus {
  State state = State::Pending;
  double time = 0;  // the newest checkpoint's time (interrupted, failed or running) [s]
  bool resumable = false;
  long pid = 0;  // the process holding the job's lock (running)
  std::string detail;
};

JobStatus job_status(const std::filesystem::path& dir, const ManifestJob& job);
// A table of the jobs and the totals; returns how many are not done.
std::size_t print_status(std::ostream& out, const std::filesystem::path& dir, const Manifest& m);

struct RunOptions {
  int jobs = 1;     // concurrent `sim run` processes
  int threads = 0;  // per job; 0 = max(1, cores / jobs)
  bool quiet = false;
  // Words put before each job's `sim run` (e.g. mpirun -np 4, or srun inside a Slurm
  // allocation): the job runs decomposed over the launcher's ranks (docs/parallel.md). Empty:
  // the plain binary. A stop then reaches the launcher as SIGUSR1, which mpirun and srun pass
  // on to every rank as it is (SIGINT/SIGTERM they follow with SIGKILL within seconds).
  std::vector<std::string> launcher;
  // The packing cache file a job's run would write ("" = none): two jobs that would prepare the
  // same packing do not start together (the second reuses the first's packing instead).
  std::function<std::filesystem::path(const std::string& scenario_text)> packing_cache;
};

// The words of a --launcher command line ("mpirun -np 4"); the first must be a program that
// execvp finds (a path, or a name in PATH), else gd::Error at --launcher. "" gives none.
std::vector<std::string> launcher_words(const std::string& text);

// Runs every job not done, `jobs` at a time; returns the exit code (0: all done; 1: some failed,
// listed on stderr; 128 + signal: stopped by SIGINT/SIGTERM, the children checkpointed).
int run_local(const std::filesystem::path& dir, const Manifest& m, const RunOptions& opt);
// Runs job `index` alone (a Slurm array task): skips it when done, resumes it when interrupted.
int run_job(const std::filesystem::path& dir, const Manifest& m, std::size_t index,
            const RunOptions& opt);

}  // namespace gd::sim::sweep
