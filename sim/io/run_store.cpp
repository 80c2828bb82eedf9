#include "sim/io/run_store.hpp"

#include <cstdio>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "sim/gas/vans_gas.hpp"
#include "sim/io/snapshot.hpp"
#include "sim/io/state_io.hpp"

namespace gd::sim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCheckpoint = "checkpoint.h5";

Provenance part_provenance(const Provenance& p) {
  Provenance q = p;
  q.extra.clear();
  return q;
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

void RunStore::check_fresh(const fs::path& output) {
  if (!output.parent_path().empty() && !fs::is_directory(output.parent_path()))
    throw Error(output.string(), "no such folder: " + output.parent_path().string());
  const fs::path dir = parts_dir(output);
  // A run killed before its step-0 checkpoint left nothing to resume: start afresh.
  if (fs::is_directory(dir) && !fs::exists(dir / kCheckpoint)) fs::remove_all(dir);
  if (fs::exists(dir))
    throw Error(dir.string(), "an interrupted run is here: continue it with `sim run --resume " +
                                  output.string() + "`, or delete the folder to start afresh");
}

RunStore RunStore::create(const fs::path& output, const Scenario& sc, const Provenance& prov) {
  check_fresh(output);
  RunStore s(output, prov);
  fs::create_directory(s.dir_);
  s.info_.scenario = sc.text;
  s.info_.overrides = sc.overrides_text();
  s.info_.command_line = prov.command_line;
  return s;
}

RunStore RunStore::open(const fs::path& output, const Provenance& prov) {
  RunStore s(output, prov);
  const fs::path ck = s.dir_ / kCheckpoint;
  if (!fs::exists(ck)) {
    if (fs::exists(output))
      throw Error(output.string(), "this run is complete; there is nothing to resume");
    throw Error(output.string(), "no interrupted run to resume (no " + ck.string() + ")");
  }
  const H5Reader r(ck);
  CheckpointInfo& i = s.info_;
  i.step = static_cast<long>(r.number_attribute("/", "step"));
  i.snapshots = static_cast<long>(r.number_attribute("/", "snapshots"));
  i.segments = static_cast<long>(r.number_attribute("/", "segments"));
  i.scenario = r.string_attribute("/", "scenario");
  i.overrides = r.string_attribute("/", "scenario_overrides");
  i.command_line = r.string_attribute("/", "run_command_line");
  i.resumes = r.string_attribute("/", "resumes");
  i.resumes += prov.command_line + "\n";
  // What was written after the checkpoint is redone.
  for (const auto& e : fs::directory_iterator(s.dir_)) {
    const std::string name = e.path().filename().string();
    const bool partial = name.find(".partial") != std::string::npos;
    long k = 0;
    const bool seg = std::sscanf(name.c_str(), "segment-%ld.h5", &k) == 1;
    if (partial || (seg && k > i.segments)) fs::remove(e.path());
  }
  return s;
}

void RunStore::restore(Simulation& sim) const {
  const fs::path ck = dir_ / kCheckpoint;
  const H5Reader r(ck);
  System sys = read_system(r, "state", sim.materials(), ck.string());
  NeighborList nl = read_neighbors(r, "neighbors", sys.size(), ck.string());
  sim.gas().load(r, "gas");
  sim.restore(std::move(sys), std::move(nl), info_.step);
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

void RunStore::checkpoint(const Simulation& sim, long snapshots) {
  // The segment first: a checkpoint must never refer to snapshots that are not on disk.
  commit_segment(snapshots);
  info_.step = sim.step_count();

  H5Writer w(dir_ / kCheckpoint, part_provenance(prov_));
  write_system(w, "state", sim.system(), true);
  write_neighbors(w, "neighbors", sim.neighbors());
  sim.gas().save(w, "gas");
  w.attribute("/", "step", static_cast<double>(info_.step));
  w.attribute("/", "snapshots", static_cast<double>(info_.snapshots));
  w.attribute("/", "segments", static_cast<double>(info_.segments));
  w.attribute("/", "scenario", info_.scenario);
  w.attribute("/", "scenario_overrides", info_.overrides);
  w.attribute("/", "run_command_line", info_.command_line);
  w.attribute("/", "resumes", info_.resumes);
  w.commit();
}

void RunStore::finish(const Simulation& sim, long snapshots, const SnapshotOptions& opt,
                      bool quiet) {
  if (segment_) commit_segment(snapshots);
  Progress progress("sim: assembling " + output_.filename().string(), snapshots, quiet,
                    "snapshots");
  Provenance p = prov_;
  p.command_line = info_.command_line;
  p.extra["scenario"] = info_.scenario;
  p.extra["scenario_overrides"] = info_.overrides;
  if (!info_.resumes.empty()) p.extra["resumed_by"] = info_.resumes;
  H5Writer out(output_, p);
  std::vector<double> times;
  std::vector<std::int64_t> steps;
  std::vector<XdmfSnapshot> index;
  for (long k = 1; k <= info_.segments; ++k) {
    const H5Reader in(segment_path(k));
    if (k == 1) {
      out.write("particles/radius", in.read<double>("particles/radius"), "m");
      out.write("particles/type", in.read<std::int32_t>("particles/type"), "1");
    }
    const auto first = static_cast<long>(in.number_attribute("/", "first_snapshot"));
    const auto count = static_cast<long>(in.number_attribute("/", "snapshots"));
    for (long s = first; s < first + count; ++s) {
      const std::string g = snapshot_group(s);
      // As stored: no decompression and recompression of every array at the end of a run.
      out.copy(in, g);
      times.push_back(in.number_attribute(g, "time"));
      steps.push_back(static_cast<std::int64_t>(in.number_attribute(g, "step")));
      index.push_back({s, times.back()});
      progress.advance();
    }
  }
  out.write("snapshots/time", times, "s");
  out.write("snapshots/step", steps, "1");
  out.attribute("/", "particles", static_cast<double>(sim.system().size()));
  out.attribute("/", "steps", static_cast<double>(sim.step_count()));
  out.attribute("/", "time", sim.time());
  out.commit();
  progress.finish();
  const fs::path xdmf = fs::path(output_).replace_extension(".xdmf");
  const auto* vans = dynamic_cast<const VansGas*>(&sim.gas());
  write_xdmf(xdmf, output_.filename().string(), sim.system().size(), index, opt.double_precision,
             vans ? &vans->grid() : nullptr);
  fs::remove_all(dir_);
}

void RunStore::discard() {
  segment_.reset();
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

}  // namespace gd::sim
