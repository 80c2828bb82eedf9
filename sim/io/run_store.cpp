#include "sim/io/run_store.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>

#include "core/error.hpp"
#include "core/output_set.hpp"
#include "core/progress.hpp"
#include "sim/dem/state_io.hpp"
#include "sim/gas/vans_gas.hpp"
#include "sim/io/snapshot.hpp"

namespace gd::sim {

namespace fs = std::filesystem;

namespace {

Provenance part_provenance(const Provenance& p) {
  Provenance q = p;
  q.extra.clear();
  return q;
}

bool is_partial(const std::string& name) {
  return name.find(".partial") != std::string::npos || name.find(".damaged") != std::string::npos;
}

// The numbers k of the files `<prefix>-k.h5` in `dir`, newest (largest) first.
std::vector<long> numbered(const fs::path& dir, const char* prefix) {
  std::vector<long> v;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return v;
  const std::string pattern = std::string(prefix) + "-%ld.h5%n";
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    long k = 0;
    int end = 0;
    if (is_partial(name)) continue;
    if (std::sscanf(name.c_str(), pattern.c_str(), &k, &end) == 1 &&
        static_cast<std::size_t>(end) == name.size())
      v.push_back(k);
  }
  std::sort(v.rbegin(), v.rend());
  return v;
}

bool has_checkpoint(const fs::path& dir) {
  return !numbered(dir, "checkpoint").empty();
}

// What a run puts in its parts folder: the lock, segments, checkpoints, their partials, locks
// and damaged copies. Anything else in a folder of that name is somebody else's.
bool run_made(const std::string& name) {
  if (name == "lock") return true;
  std::string base = name;
  if (!base.empty() && base.front() == '.') base.erase(0, 1);  // .segment-000002.h5.lock
  return base.rfind("segment-", 0) == 0 || base.rfind("checkpoint-", 0) == 0;
}

// The names in `dir` that no run made (empty: all are a run's).
std::vector<std::string> foreign_files(const fs::path& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (!run_made(e.path().filename().string())) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

// Removes what a run made in `dir`, and `dir` itself once empty; never anything else.
void remove_run_files(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (run_made(e.path().filename().string())) fs::remove_all(e.path(), ec);
  fs::remove(dir, ec);  // only when empty
}

// Sets a damaged file aside (it is not ours to delete: it may be all that is left of a result).
fs::path set_aside(const fs::path& p) {
  fs::path q = p;
  q += ".damaged";
  for (int i = 2; fs::exists(q); ++i) {
    q = p;
    q += ".damaged-" + std::to_string(i);
  }
  fs::rename(p, q);
  return q;
}

// A segment whose snapshots are all there and readable, starting at snapshot `first`; returns
// how many it holds. The last snapshot's positions are read in full: a truncated file fails
// there even when its metadata survived.
long check_segment(const fs::path& p, long first) {
  try {
    const H5Reader in(p);
    const auto f = static_cast<long>(in.number_attribute("/", "first_snapshot"));
    const auto n = static_cast<long>(in.number_attribute("/", "snapshots"));
    if (f != first)
      throw Error(p.string(), "starts at snapshot " + std::to_string(f) + ", expected " +
                                  std::to_string(first));
    if (n < 0) throw Error(p.string(), "a negative snapshot count");
    for (long s = f; s < f + n; ++s)
      if (!in.has(snapshot_group(s) + "/x"))
        throw Error(p.string(), "snapshot " + std::to_string(s) + " is missing");
    if (n > 0) (void)in.read<double>(snapshot_group(f + n - 1) + "/x");
    return n;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(p.string(), e.what());
  }
}

// The object a checkpoint's header attributes are on: "/" or the prefix's group.
std::string header_object(const std::string& prefix) {
  return prefix.empty() ? "/" : "/" + prefix.substr(0, prefix.size() - 1);
}

// The header of a checkpoint (under `prefix`: "" or "restart/"), after checking that its state
// arrays can be read.
CheckpointInfo read_checkpoint_header(const fs::path& p, const std::string& prefix = "") {
  try {
    const H5Reader r(p);
    const std::string o = header_object(prefix);
    CheckpointInfo i;
    i.step = static_cast<long>(r.number_attribute(o, "step"));
    i.snapshots = static_cast<long>(r.number_attribute(o, "snapshots"));
    i.segments = static_cast<long>(r.number_attribute(o, "segments"));
    i.scenario = r.string_attribute(o, "scenario");
    i.overrides = r.string_attribute(o, "scenario_overrides");
    i.command_line = r.string_attribute(o, "run_command_line");
    i.resumes = r.string_attribute(o, "resumes");
    for (const char* a : {"state/x", "state/v", "state/omega", "state/f", "state/torque"})
      (void)r.read<double>(prefix + a);
    return i;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(p.string(), e.what());
  }
}

// What `output` is, for a --resume that finds no parts.
std::string describe_output(const fs::path& output) {
  try {
    const H5Reader r(output);
    if (r.has(kSnapshotTimes) && r.has(kParticleRadius))
      return r.has(kRestartPositions)
                 ? "this run is complete; there is nothing to resume (continue it to a later "
                   "time with --until T)"
                 : "this run is complete; there is nothing to resume (it has no /restart state "
                   "to continue from: it was written by an older granudrop)";
    return "an HDF5 file but not a run file of `sim run`; there is nothing to resume";
  } catch (const Error& e) {
    return "not a run file of `sim run` (" + e.reason() + "); there is nothing to resume";
  }
}

}  // namespace

RunStore::RunStore(fs::path output, Provenance prov)
    : output_(std::move(output)), dir_(parts_dir(output_)), prov_(std::move(prov)) {}
RunStore::RunStore(RunStore&&) noexcept = default;
RunStore::~RunStore() = default;

fs::path RunStore::parts_dir(const fs::path& output) {
  fs::path p = output;
  p += ".parts";
  return p;
}

fs::path RunStore::segment_path(long k) const {
  char name[32];
  std::snprintf(name, sizeof name, "segment-%06ld.h5", k);
  return dir_ / name;
}

fs::path RunStore::checkpoint_path(long segments) const {
  char name[40];
  std::snprintf(name, sizeof name, "checkpoint-%06ld.h5", segments);
  return dir_ / name;
}

void RunStore::check_fresh(const fs::path& output) {
  const fs::path parent = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  if (!fs::is_directory(parent)) throw Error(output.string(), "no such folder: " + parent.string());
  if (fs::is_directory(output))
    throw Error(output.string(),
                "is a folder: give the run file to write, e.g. " + (output / "run.h5").string());
  if (access(parent.c_str(), W_OK | X_OK) != 0)
    throw Error(output.string(),
                "cannot write in " + parent.string() + ": " + std::strerror(errno));
  const fs::path dir = parts_dir(output);
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw Error(dir.string(), "exists and is not a folder");
  if (fs::is_directory(dir))
    if (const auto f = foreign_files(dir); !f.empty())
      throw Error(dir.string(), "holds files that are not a run's (" + f.front() +
                                    (f.size() > 1 ? ", ..." : "") +
                                    "): this folder is where the run keeps its parts; move them "
                                    "away or write the run elsewhere");
  // The XDMF sidecar is written at the end: a folder in its place is named now, not after the run.
  if (const fs::path xdmf = fs::path(output).replace_extension(".xdmf"); fs::is_directory(xdmf))
    throw Error(xdmf.string(), "is a folder: the run's XDMF sidecar cannot be written there");
  // Throws at once when a live run holds the folder.
  const RunLock probe = RunLock::acquire(dir, false);
  // A run killed before its step-0 checkpoint left nothing to resume: start afresh.
  if (fs::is_directory(dir) && !has_checkpoint(dir)) remove_run_files(dir);
  if (fs::exists(dir))
    throw Error(dir.string(), "an interrupted run is here: continue it with `sim run --resume " +
                                  output.string() + "`, or delete the folder to start afresh");
}

RunStore RunStore::create(const fs::path& output, const Scenario& sc, const Provenance& prov) {
  check_fresh(output);
  RunStore s(output, prov);
  s.lock_ = RunLock::acquire(s.dir_, true);
  // Another run may have started between the check and the lock.
  if (has_checkpoint(s.dir_))
    throw Error(s.dir_.string(), "an interrupted run is here: continue it with `sim run --resume " +
                                     output.string() + "`");
  s.info_.scenario = sc.text;
  s.info_.overrides = sc.overrides_text();
  s.info_.command_line = prov.command_line;
  return s;
}

RunStore RunStore::open(const fs::path& output, const Provenance& prov) {
  RunStore s(output, prov);
  s.lock_ = RunLock::acquire(s.dir_, false);
  const std::vector<long> cks = numbered(s.dir_, "checkpoint");
  if (!s.lock_.held() || cks.empty()) {
    if (fs::exists(output)) throw Error(output.string(), describe_output(output));
    throw Error(output.string(),
                "no interrupted run to resume (no checkpoint in " + s.dir_.string() + ")");
  }
  // The run file is written at the end: a place it cannot go is named now, not after the run.
  const fs::path parent = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  if (fs::is_directory(output))
    throw Error(output.string(), "is a folder: the run file cannot be written there");
  if (access(parent.c_str(), W_OK | X_OK) != 0)
    throw Error(output.string(),
                "cannot write in " + parent.string() + ": " + std::strerror(errno));
  // The newest checkpoint that can be read and whose segments all can.
  std::map<long, std::string> bad_segments;  // k -> reason
  std::map<long, long> segment_counts;       // k -> snapshots in it
  std::vector<std::pair<fs::path, std::string>> damaged;
  long chosen = -1;
  std::string why_not;
  for (const long k : cks) {
    const fs::path ck = s.checkpoint_path(k);
    CheckpointInfo i;
    try {
      i = read_checkpoint_header(ck);
    } catch (const Error& e) {
      damaged.emplace_back(ck, e.reason());
      why_not = ck.string() + ": " + e.reason();
      continue;
    }
    long first = 0;
    std::string bad;
    for (long j = 1; j <= i.segments && bad.empty(); ++j) {
      if (const auto b = bad_segments.find(j); b != bad_segments.end()) {
        bad = b->second;
        break;
      }
      try {
        if (!segment_counts.count(j)) segment_counts[j] = check_segment(s.segment_path(j), first);
        first += segment_counts[j];
      } catch (const Error& e) {
        bad_segments[j] = e.reason();
        damaged.emplace_back(s.segment_path(j), e.reason());
        bad = s.segment_path(j).string() + ": " + e.reason();
      }
    }
    if (bad.empty() && first != i.snapshots)
      bad = ck.string() + ": refers to " + std::to_string(i.snapshots) +
            " snapshots, the segments hold " + std::to_string(first);
    if (!bad.empty()) {
      why_not = bad;
      continue;
    }
    chosen = k;
    s.info_ = i;
    break;
  }
  if (chosen < 0)
    throw Error(s.dir_.string(),
                "no usable checkpoint (" + why_not +
                    "); nothing was changed: start the run afresh after moving the folder away");
  for (const auto& [p, reason] : damaged) {
    if (!fs::exists(p)) continue;
    const fs::path q = set_aside(p);
    s.repairs_.push_back(p.string() + ": " + reason + "; set aside as " + q.filename().string() +
                         ", re-simulated from step " + std::to_string(s.info_.step) + " (" +
                         s.checkpoint_path(chosen).filename().string() + ")");
  }
  s.info_.resumes += prov.command_line + "\n";
  // What was written after the chosen checkpoint is redone.
  for (const auto& e : fs::directory_iterator(s.dir_)) {
    const std::string name = e.path().filename().string();
    if (name.find(".damaged") != std::string::npos) continue;
    long k = 0;
    int end = 0;
    const bool partial = name.find(".partial") != std::string::npos;
    const bool seg = std::sscanf(name.c_str(), "segment-%ld.h5%n", &k, &end) == 1;
    const bool ck = !seg && std::sscanf(name.c_str(), "checkpoint-%ld.h5%n", &k, &end) == 1;
    if (partial || (seg && k > s.info_.segments) || (ck && k > chosen)) fs::remove(e.path());
  }
  s.checkpoints_ = 1;
  s.ck_segments_ = s.info_.segments;
  s.current_ck_ = s.checkpoint_path(chosen);
  for (const long k : cks)
    if (k < chosen && fs::exists(s.checkpoint_path(k))) {
      s.previous_ck_ = s.checkpoint_path(k);
      break;
    }
  return s;
}

bool RunStore::extendable(const fs::path& output) {
  std::error_code ec;
  if (!fs::is_regular_file(output, ec) || has_checkpoint(parts_dir(output))) return false;
  try {
    const H5Reader r(output);
    return r.has(kSnapshotTimes) && r.has(kRestartPositions);
  } catch (const std::exception&) {
    return false;
  }
}

RunStore RunStore::extend(const fs::path& output, const Provenance& prov, bool quiet) {
  if (!extendable(output)) {
    if (has_checkpoint(parts_dir(output)))
      throw Error(output.string(),
                  "an interrupted run is here: continue it first with `sim run "
                  "--resume " +
                      output.string() + "`");
    throw Error(output.string(),
                fs::exists(output) ? describe_output(output) : "no such run file to continue");
  }
  RunStore s(output, prov);
  if (fs::is_directory(s.dir_))
    if (const auto f = foreign_files(s.dir_); !f.empty())
      throw Error(s.dir_.string(), "holds files that are not a run's (" + f.front() +
                                       "): move them away to continue the run here");
  const fs::path parent = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  if (access(parent.c_str(), W_OK | X_OK) != 0)
    throw Error(output.string(),
                "cannot write in " + parent.string() + ": " + std::strerror(errno));
  s.lock_ = RunLock::acquire(s.dir_, true);
  try {
    const H5Reader in(output);
    s.info_ = read_checkpoint_header(output, "restart/");
    const auto times = in.read<double>(kSnapshotTimes);
    const auto n = static_cast<long>(times.size());
    if (n != s.info_.snapshots)
      throw Error(output.string(), "its /restart state follows snapshot " +
                                       std::to_string(s.info_.snapshots) + " but it holds " +
                                       std::to_string(n));
    // The run's snapshots as they are stored (not decompressed): the new run file's first ones.
    Progress progress("sim: copying " + output.filename().string() + "'s snapshots", n, quiet,
                      "snapshots");
    H5Writer seg(s.segment_path(1), part_provenance(prov));
    seg.copy(in, "particles");
    seg.copy(in, "types");
    for (long k = 0; k < n; ++k) {
      seg.copy(in, snapshot_group(k));
      progress.advance();
    }
    seg.attribute("/", "first_snapshot", 0.0);
    seg.attribute("/", "snapshots", static_cast<double>(n));
    seg.commit();
    progress.finish();
  } catch (...) {
    remove_run_files(s.dir_);
    throw;
  }
  s.info_.segments = 1;
  s.info_.resumes += prov.command_line + "\n";
  s.current_ck_ = output;
  s.state_prefix_ = "restart/";
  s.ck_segments_ = 1;
  return s;
}

RunStore::State RunStore::read_state(Simulation& sim) const {
  const H5Reader r(current_ck_);
  const std::string& q = state_prefix_;
  if (!r.has(q + "state/x_ref"))
    throw Error(current_ck_.string(),
                "a checkpoint of an older granudrop (particles in internal order, no "
                "state/x_ref): finish the run with that version, or start it afresh");
  State st;
  st.system = read_system(r, q + "state", sim.materials(), current_ck_.string());
  // Id order: row k is particle k (read_system checked the ids are 0..N-1).
  for (std::size_t i = 0; i < st.system.size(); ++i)
    if (st.system.id[i] != static_cast<std::int32_t>(i))
      throw Error(current_ck_.string() + ": state/id", "not in id order");
  st.x_ref = read_positions(r, q + "state/x_ref", st.system.size(), current_ck_.string());
  st.history = read_history(r, q + "history");
  st.builds = static_cast<long>(r.number_attribute(header_object(q), "builds"));
  sim.gas().load(r, q + "gas", st.system);
  return st;
}

H5Writer& RunStore::segment() {
  if (!segment_) {
    segment_ = std::make_unique<H5Writer>(segment_path(info_.segments + 1), part_provenance(prov_));
    segment_first_ = info_.snapshots;
  }
  return *segment_;
}

void RunStore::commit_segment(long snapshots) {
  H5Writer& seg = segment();
  seg.attribute("/", "first_snapshot", static_cast<double>(segment_first_));
  seg.attribute("/", "snapshots", static_cast<double>(snapshots - segment_first_));
  seg.commit();
  segment_.reset();
  ++info_.segments;
  info_.snapshots = snapshots;
}

void RunStore::checkpoint(const Simulation& sim, const GatheredState& g, long snapshots) {
  // The segment first: a checkpoint must never refer to snapshots that are not on disk.
  commit_segment(snapshots);
  info_.step = sim.step_count();

  // A new name each time, never a replacement: a crash at any point leaves the previous
  // checkpoint whole.
  const fs::path path = checkpoint_path(info_.segments);
  H5Writer w(path, part_provenance(prov_));
  write_state(w, "", sim, g);
  w.commit();
  ++checkpoints_;
  ck_segments_ = info_.segments;
  // Two generations: the one before stays in case the newest (or its last segment) is damaged.
  if (!previous_ck_.empty()) {
    std::error_code ec;
    fs::remove(previous_ck_, ec);
  }
  // The run file an extension started from is not a checkpoint of this folder's to remove.
  previous_ck_ = state_prefix_.empty() ? current_ck_ : fs::path();
  current_ck_ = path;
  state_prefix_.clear();
}

void RunStore::write_state(H5Writer& w, const std::string& prefix, const Simulation& sim,
                           const GatheredState& g) const {
  write_system(w, prefix + "state", g.system, true);
  write_positions(w, prefix + "state/x_ref", g.x_ref);
  write_history(w, prefix + "history", g.history);
  sim.gas().save(w, prefix + "gas", g.system);
  const std::string o = header_object(prefix);
  w.attribute(o, "builds", static_cast<double>(sim.neighbors().builds));
  w.attribute(o, "step", static_cast<double>(info_.step));
  w.attribute(o, "snapshots", static_cast<double>(info_.snapshots));
  w.attribute(o, "segments", static_cast<double>(info_.segments));
  w.attribute(o, "scenario", info_.scenario);
  w.attribute(o, "scenario_overrides", info_.overrides);
  w.attribute(o, "run_command_line", info_.command_line);
  w.attribute(o, "resumes", info_.resumes);
}

namespace {

struct Assembled {
  std::vector<double> times;
  std::vector<std::int64_t> steps;
  std::vector<XdmfSnapshot> index;
};

// The snapshots of segments 1..n of `store`'s folder into `out`, as stored (no decompression
// and recompression of every array), with the particle and type tables of the first.
Assembled assemble_segments(H5Writer& out, long n, const std::function<fs::path(long)>& segment,
                            Progress& progress) {
  Assembled a;
  for (long k = 1; k <= n; ++k) {
    const H5Reader in(segment(k));
    if (k == 1) {
      out.copy(in, "particles");
      out.copy(in, "types");
    }
    const auto first = static_cast<long>(in.number_attribute("/", "first_snapshot"));
    const auto count = static_cast<long>(in.number_attribute("/", "snapshots"));
    for (long s = first; s < first + count; ++s) {
      const std::string g = snapshot_group(s);
      out.copy(in, g);
      a.times.push_back(in.number_attribute(g, "time"));
      a.steps.push_back(static_cast<std::int64_t>(in.number_attribute(g, "step")));
      a.index.push_back({s, a.times.back()});
      progress.advance();
    }
  }
  out.write(kSnapshotTimes, a.times, "s");
  out.write(kSnapshotSteps, a.steps, "1");
  return a;
}

}  // namespace

void RunStore::finish(const Simulation& sim, const GatheredState& g, std::size_t particles,
                      long snapshots, const SnapshotOptions& opt, bool quiet,
                      std::shared_ptr<OutputSet> outputs,
                      const std::function<void()>& before_commit) {
  if (!outputs) outputs = std::make_shared<OutputSet>(prov_.tool.empty() ? "sim" : prov_.tool);
  if (segment_) commit_segment(snapshots);
  Progress progress("sim: assembling " + output_.filename().string(), snapshots, quiet,
                    "snapshots");
  Provenance p = prov_;
  p.command_line = info_.command_line;
  p.extra["scenario"] = info_.scenario;
  p.extra["scenario_overrides"] = info_.overrides;
  if (!info_.resumes.empty()) p.extra["resumed_by"] = info_.resumes;
  p.outputs = outputs;
  H5Writer out(output_, p);
  const Assembled a = assemble_segments(
      out, info_.segments, [this](long k) { return segment_path(k); }, progress);
  out.attribute("/", "particles", static_cast<double>(particles));
  out.attribute("/", "steps", static_cast<double>(sim.step_count()));
  out.attribute("/", "time", sim.time());
  info_.step = sim.step_count();
  write_state(out, "restart/", sim, g);
  out.commit();
  progress.finish();
  const fs::path xdmf = fs::path(output_).replace_extension(".xdmf");
  const auto* vans = dynamic_cast<const VansGas*>(&sim.gas());
  write_xdmf(xdmf, output_.filename().string(), particles, a.index, opt.double_precision,
             vans ? &vans->grid() : nullptr, outputs.get());
  if (before_commit) before_commit();
  outputs->commit();
  remove_run_files(dir_);  // what the run made; a file somebody put there stays
  checkpoints_ = 0;
}

SoFar RunStore::assemble_so_far(const fs::path& output, const fs::path& to, const Provenance& prov,
                                bool quiet) {
  RunStore s(output, prov);
  // Read only: the run may be live (its lock is not taken). Segments are committed atomically
  // with their checkpoint, so the newest readable checkpoint names segments that are complete.
  const std::vector<long> cks = numbered(s.dir_, "checkpoint");
  if (cks.empty())
    throw Error(output.string(),
                fs::exists(output)
                    ? "the run is complete: " + output.string() + " is its run file"
                    : "no run in progress here (no checkpoint in " + s.dir_.string() + ")");
  CheckpointInfo info;
  std::string why;
  bool found = false;
  for (const long k : cks) {
    try {
      info = read_checkpoint_header(s.checkpoint_path(k));
      long first = 0;
      for (long j = 1; j <= info.segments; ++j) first += check_segment(s.segment_path(j), first);
      found = first == info.snapshots;
      if (found) break;
      why = "its segments do not hold its snapshots";
    } catch (const Error& e) {
      why = e.reason();
    }
  }
  if (!found || info.snapshots == 0)
    throw Error(s.dir_.string(),
                found ? "no snapshot committed yet" : "no readable checkpoint (" + why + ")");
  Progress progress("sim: assembling " + to.filename().string(), info.snapshots, quiet,
                    "snapshots");
  Provenance p = prov;
  p.command_line = info.command_line;
  p.extra["scenario"] = info.scenario;
  p.extra["scenario_overrides"] = info.overrides;
  p.extra["so_far_of"] = output.string();
  if (!info.resumes.empty()) p.extra["resumed_by"] = info.resumes;
  H5Writer out(to, p);
  const Assembled a = assemble_segments(
      out, info.segments, [&s](long k) { return s.segment_path(k); }, progress);
  out.attribute("/", "steps", static_cast<double>(info.step));
  out.attribute("/", "time", a.times.empty() ? 0.0 : a.times.back());
  out.commit();
  progress.finish();
  return {static_cast<long>(a.times.size()), a.times.empty() ? 0.0 : a.times.back()};
}

void RunStore::discard() {
  segment_.reset();
  std::error_code ec;
  if (checkpoints_ == 0) {
    // Nothing to resume: the folder holds only what this process put there.
    if (lock_.created_folder() || !has_checkpoint(dir_)) remove_run_files(dir_);
    return;
  }
  // Segments committed after the newest checkpoint (by finish()) are redone by a resumption.
  for (long k = ck_segments_ + 1; k <= info_.segments; ++k) fs::remove(segment_path(k), ec);
}

}  // namespace gd::sim
