#include "sim/io/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "sim/gas/gas_factory.hpp"
#include "sim/io/run_store.hpp"
#include "sim/io/snapshot.hpp"
#include "sim/io/stop_signal.hpp"
#include "sim/scene/packing.hpp"

namespace gd::sim {

namespace {

SnapshotOptions snapshot_options(const Scenario& sc) {
  return {sc.output.contacts, sc.output.double_precision};
}

// A blown-up run (a time step far too large for the contacts, say) stops with an error
// instead of writing NaN snapshots.
void check_finite(const Simulation& sim) {
  const System& s = sim.system();
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!std::isfinite(s.x[i].x) || !std::isfinite(s.x[i].y) || !std::isfinite(s.x[i].z) ||
        !std::isfinite(s.v[i].x) || !std::isfinite(s.v[i].y) || !std::isfinite(s.v[i].z))
      throw Error("step " + std::to_string(sim.step_count()),
                  "particle " + std::to_string(s.id[i]) +
                      " has a non-finite position or velocity (the simulation blew up)");
}

// The LIGGGHTS-style thermo line printed with each snapshot: time, kinetic energy, contacts,
// the largest overlap relative to the smaller diameter, the gas solver's state and the rate.
void print_thermo(const Simulation& sim, const ContactStats& st, double rate) {
  const System& s = sim.system();
  double ke = 0;
  for (std::size_t i = 0; i < s.size(); ++i) ke += 0.5 * s.mass[i] * norm2(s.v[i]);
  long contacts = 0;
  double worst = 0;
  const NeighborList& nl = sim.neighbors();
  for (std::size_t i = 0; i < s.size() && i + 1 < nl.offset.size(); ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (uk >= st.pair_touch.size() || !st.pair_touch[uk]) continue;
      ++contacts;
      const auto j = static_cast<std::size_t>(nl.partner[uk]);
      const double d = s.radius[i] + s.radius[j] - norm(s.x[i] - s.x[j]);
      worst = std::max(worst, d / (2 * std::min(s.radius[i], s.radius[j])));
    }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "sim: t %.4f s  KE %.4g J  contacts %ld  max overlap %.3g d  %.3g particle-steps/s",
                sim.time(), ke, contacts, worst, rate);
  std::string line = buf;
  if (sim.gas().name() != "none") {
    const GasStatus g = sim.gas().status();
    std::snprintf(buf, sizeof buf, "  gas: cg %d it, continuity %.2g, mean eps %.4f, lost %.3g m3",
                  g.iterations, g.continuity, g.mean_eps, g.lost_volume);
    line += buf;
  }
  std::cerr << line << "\n";
}

Simulation make_simulation(const Scenario& sc, System s, ContactHistory h) {
  return Simulation(std::move(s), sc.materials(), sc.walls(), sc.dem_settings(),
                    make_gas(sc.gas, sc.box, sc.dt), std::move(h));
}

// A failure after a checkpoint keeps it (RunStore::discard): the error says how to go on.
[[noreturn]] void rethrow_resumable(const RunStore& store, const RunOptions& opt) {
  try {
    throw;
  } catch (const Error& e) {
    if (!store.resumable()) throw;
    throw Error(e.where(), e.reason() + "; the checkpoints are kept in " +
                               RunStore::parts_dir(opt.output).string() +
                               ": continue with `sim run --resume " + opt.output.string() + "`");
  }
}

// The time loop. A failure (an exception) removes only what came after the last checkpoint.
RunReport advance(const Scenario& sc, Simulation& sim, RunStore& store, long snapshots,
                  const RunOptions& opt) {
  install_stop_handlers();
  const SnapshotOptions so = snapshot_options(sc);
  const long every = sc.output.snapshot_every, ck = sc.output.checkpoint_every;
  RunReport rep;
  rep.particles = sim.system().size();
  try {
    Progress progress("sim", sc.steps - sim.step_count(), opt.quiet, "steps");
    const auto t0 = std::chrono::steady_clock::now();
    const long first = sim.step_count();
    while (sim.step_count() < sc.steps) {
      const long next = sim.step_count() + 1;
      const bool snap = next % every == 0 || next == sc.steps;
      if (snap) {
        ContactStats st;
        sim.step(&st);
        check_finite(sim);
        write_snapshot(store.segment(), snapshots++, sim, st, so);
        if (!opt.quiet) {
          const double wall =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          print_thermo(sim, st,
                       wall > 0 ? static_cast<double>(next - first) *
                                      static_cast<double>(sim.system().size()) / wall
                                : 0.0);
        }
      } else {
        sim.step();
      }
      if (opt.on_step) opt.on_step(sim);
      progress.advance();
      const int sig = stop_requested();
      if (sig && next < sc.steps) {
        store.checkpoint(sim, snapshots);
        rep.signal = sig;
        break;
      }
      if (ck > 0 && next % ck == 0 && next < sc.steps) store.checkpoint(sim, snapshots);
    }
    rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long done = sim.step_count() - first;
    rep.particle_steps_per_s =
        rep.wall_seconds > 0
            ? static_cast<double>(done) * static_cast<double>(rep.particles) / rep.wall_seconds
            : 0;
    rep.step = sim.step_count();
    rep.time = sim.time();
    rep.snapshots = snapshots;
    if (rep.signal) return rep;
    progress.finish();
    store.finish(sim, snapshots, so, opt.quiet);
    rep.completed = true;
  } catch (...) {
    store.discard();
    rethrow_resumable(store, opt);
  }
  return rep;
}

}  // namespace

RunReport run_scenario(const Scenario& sc, const RunOptions& opt) {
  Provenance prov = opt.provenance;
  prov.extra["scenario"] = sc.text;
  prov.extra["scenario_overrides"] = sc.overrides_text();
  // Lock the run and refuse to clobber an interrupted one before spending time on the packing.
  RunStore store = RunStore::create(opt.output, sc, prov);
  long snapshots = 0;
  std::optional<Simulation> simulation;
  bool from_cache = false;
  try {
    Packing packing = prepare_packing(sc, {opt.cache_dir, opt.quiet});
    from_cache = packing.from_cache;
    // Moved, not copied: the packing's arrays would otherwise stay allocated for the whole run.
    simulation.emplace(make_simulation(sc, system_from_packing(std::move(packing.particles), sc),
                                       std::move(packing.history)));
    Simulation& sim = *simulation;
    ContactStats st;
    sim.setup(&st);
    H5Writer& seg = store.segment();
    write_particle_constants(seg, sim);
    write_snapshot(seg, snapshots++, sim, st, snapshot_options(sc));
    store.checkpoint(sim, snapshots);  // step 0: a run can always be resumed
    if (opt.on_step) opt.on_step(sim);
  } catch (...) {
    store.discard();
    throw;
  }
  RunReport rep = advance(sc, *simulation, store, snapshots, opt);
  rep.packing_from_cache = from_cache;
  return rep;
}

RunReport resume_run(const RunOptions& opt) {
  RunStore store = RunStore::open(opt.output, opt.provenance);
  for (const auto& line : store.repairs()) std::cerr << "sim: warning: " << line << "\n";
  const std::string where = store.checkpoint_file().string() + " (scenario)";
  const Scenario sc =
      parse_scenario(store.info().scenario, where, split_overrides(store.info().overrides));
  Simulation sim = make_simulation(sc, System{}, {});
  store.restore(sim);
  return advance(sc, sim, store, store.info().snapshots, opt);
}

}  // namespace gd::sim
