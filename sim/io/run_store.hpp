#pragma once
// Where a run keeps its output while it runs, so that it can be resumed after a crash, a
// SIGKILL or a SIGINT/SIGTERM (docs/architecture.md: no partial outputs; checkpoints):
//   <run.h5>.parts/lock                  held (flock) by the one process running it (run_lock.hpp)
//   <run.h5>.parts/segment-000001.h5 …   the snapshots taken between two checkpoints, each
//                                        segment written atomically when its checkpoint is
//   <run.h5>.parts/checkpoint-000003.h5  the complete state after segment 3 (particles in id
//                                        order with forces and their positions at the last
//                                        neighbour-list build, contact histories by id), so it
//                                        resumes on any number of ranks; the newest two are kept,
//                                        so a damaged newest segment or checkpoint can be redone
//                                        from the one before
// A resumed run checks the segments and checkpoints, sets damaged ones aside (renamed
// *.damaged, reported), drops what came after the newest good checkpoint and continues from it
// bit-identically. When the run completes, the segments are assembled into <run.h5> (and
// <run.xdmf>), the final state goes into its /restart group (a checkpoint's content) and the
// folder is removed. A run that fails keeps its checkpoints: nothing that can be resumed is ever
// deleted. A complete run is extended (`sim run --resume run.h5 --until T`) by extend(): its
// snapshots become the first segment of a new parts folder and /restart its checkpoint, so the
// extension is resumable like any run and lands as a new run.h5 only when it completes.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/h5_file.hpp"
#include "core/provenance.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/io/run_lock.hpp"
#include "sim/io/snapshot.hpp"
#include "sim/io/xdmf.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

struct CheckpointInfo {
  long step = 0;
  long snapshots = 0;  // snapshots written before it
  long segments = 0;   // segments committed before it
  std::string scenario;
  std::string overrides;     // Scenario::overrides_text()
  std::string command_line;  // of the run that started it
  std::string resumes;       // command lines of the resumptions, one per line
};

// What assemble_so_far wrote.
struct SoFar {
  long snapshots = 0;
  double time = 0;  // of the last one [s]
};

class RunStore {
 public:
  // A fresh run: takes the run's lock and refuses to overwrite the parts of an interrupted one.
  static RunStore create(const std::filesystem::path& output, const Scenario& sc,
                         const Provenance& prov);
  // An interrupted run: reads the checkpoint (into `sim`, which must have been built from the
  // scenario in info()) and discards what came after it.
  static RunStore open(const std::filesystem::path& output, const Provenance& prov);
  // A complete run to be continued: takes the lock, makes the parts folder with the run's
  // snapshots as its first segment and reads the state from the run file's /restart group. The
  // run file stays as it is until the extension completes.
  static RunStore extend(const std::filesystem::path& output, const Provenance& prov, bool quiet);
  // Whether `output` is a complete run file that extend() can continue.
  static bool extendable(const std::filesystem::path& output);
  // The scenario overrides the run continues with (`--until`: a longer run.duration); the
  // checkpoints and the run file record them.
  void set_overrides(const std::string& overrides) { info_.overrides = overrides; }
  RunStore(RunStore&&) noexcept;
  RunStore& operator=(RunStore&&) = delete;
  ~RunStore();

  static std::filesystem::path parts_dir(const std::filesystem::path& output);
  // `sim peek`: the snapshots a live or interrupted run has committed so far (up to its newest
  // checkpoint), as a run file at `to` that every reader takes; the run is only read.
  static SoFar assemble_so_far(const std::filesystem::path& output, const std::filesystem::path& to,
                               const Provenance& prov, bool quiet);
  // Throws when `output` cannot be written (a folder, no such folder, not writable) or when a
  // live or interrupted run writes to it (its parts would be lost).
  static void check_fresh(const std::filesystem::path& output);
  const CheckpointInfo& info() const { return info_; }
  // The checkpoint restore() reads.
  const std::filesystem::path& checkpoint_file() const { return current_ck_; }
  // Reads the checkpoint's state (and the gas's, into sim.gas()) for Simulation::restore.
  struct State {
    System system;
    std::vector<Vec3> x_ref;
    ContactHistory history;
    long builds = 0;
  };
  State read_state(Simulation& sim) const;

  // The segment the next snapshots go to.
  H5Writer& segment();
  // Commits the current segment and records the state `sim` is in (`g`: sim.gather()).
  void checkpoint(const Simulation& sim, const GatheredState& g, long snapshots);
  // Assembles the output file and its XDMF sidecar (`snapshots` written in all) into `outputs`
  // (a set of its own when null), calls `before_commit` (the run's other outputs join the set),
  // commits the set, and only then removes the parts.
  // `g` is the final state (sim.gather(nullptr)), kept as /restart.
  void finish(const Simulation& sim, const GatheredState& g, std::size_t particles, long snapshots,
              const SnapshotOptions& opt, bool quiet, std::shared_ptr<OutputSet> outputs = {},
              const std::function<void()>& before_commit = {});
  // After a failure: removes what this process wrote after its last checkpoint (all of the
  // folder when no checkpoint was written yet); the checkpoints stay so the run can be resumed.
  void discard();
  // Whether a checkpoint is on disk (a failed run can then be resumed).
  bool resumable() const { return checkpoints_ > 0; }
  // What open() found damaged and set aside, one line each (for the user).
  const std::vector<std::string>& repairs() const { return repairs_; }

 private:
  RunStore(std::filesystem::path output, Provenance prov);
  std::filesystem::path segment_path(long k) const;
  std::filesystem::path checkpoint_path(long segments) const;
  void commit_segment(long snapshots);
  // A checkpoint's content under `prefix` ("" or "restart/"): the state, its histories, the
  // gas and the header attributes on the prefix's group.
  void write_state(H5Writer& w, const std::string& prefix, const Simulation& sim,
                   const GatheredState& g) const;
  std::filesystem::path output_, dir_;
  Provenance prov_;
  RunLock lock_;
  CheckpointInfo info_;
  long checkpoints_ = 0;  // checkpoint files in the folder
  long ck_segments_ = 0;  // segments the newest checkpoint refers to
  std::filesystem::path current_ck_, previous_ck_;
  std::string state_prefix_;  // of current_ck_'s state: "restart/" when it is the run file
  std::vector<std::string> repairs_;
  std::unique_ptr<H5Writer> segment_;
  long segment_first_ = 0;
};

}  // namespace gd::sim
