#pragma once
// Where a run keeps its output while it runs, so that it can be resumed after a crash, a
// SIGKILL or a SIGINT/SIGTERM (DESIGN.md: no partial outputs; checkpoints):
//   <run.h5>.parts/segment-000001.h5 …  the snapshots taken between two checkpoints, each
//                                       segment written atomically when its checkpoint is
//   <run.h5>.parts/checkpoint.h5        the complete state at the last checkpoint (particles in
//                                       their internal order, the Verlet list with its contact
//                                       histories, forces), atomically replaced each time
// A resumed run drops what came after the checkpoint and continues from it bit-identically.
// When the run completes, the segments are assembled into <run.h5> (and <run.xdmf>) and the
// folder is removed.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/h5_file.hpp"
#include "core/provenance.hpp"
#include "sim/dem/simulation.hpp"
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

class RunStore {
 public:
  // A fresh run: refuses to overwrite the parts of an interrupted one.
  static RunStore create(const std::filesystem::path& output, const Scenario& sc,
                         const Provenance& prov);
  // An interrupted run: reads the checkpoint (into `sim`, which must have been built from the
  // scenario in info()) and discards what came after it.
  static RunStore open(const std::filesystem::path& output, const Provenance& prov);
  RunStore(RunStore&&) noexcept;
  RunStore& operator=(RunStore&&) = delete;
  ~RunStore();

  static std::filesystem::path parts_dir(const std::filesystem::path& output);
  // Throws when an interrupted run writes to `output` (its parts would be lost).
  static void check_fresh(const std::filesystem::path& output);
  const CheckpointInfo& info() const { return info_; }
  void restore(Simulation& sim) const;

  // The segment the next snapshots go to.
  H5Writer& segment();
  // Commits the current segment and records the state `sim` is in.
  void checkpoint(const Simulation& sim, long snapshots);
  // Assembles the output file and its XDMF sidecar (`snapshots` written in all), removes the
  // parts.
  void finish(const Simulation& sim, long snapshots, const SnapshotOptions& opt, bool quiet);
  // Removes the parts (a run that failed with an error has nothing to resume).
  void discard();

 private:
  RunStore(std::filesystem::path output, Provenance prov);
  std::filesystem::path segment_path(long k) const;
  void commit_segment(long snapshots);
  std::filesystem::path output_, dir_;
  Provenance prov_;
  CheckpointInfo info_;
  std::unique_ptr<H5Writer> segment_;
  long segment_first_ = 0;
};

}  // namespace gd::sim
