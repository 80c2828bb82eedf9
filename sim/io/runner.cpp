#include "sim/io/runner.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "core/progress.hpp"
#include "sim/io/run_store.hpp"
#include "sim/io/snapshot.hpp"
#include "sim/scene/packing.hpp"
#include "sim/scene/simulation_builder.hpp"

namespace gd::sim {

namespace {

SnapshotOptions snapshot_options(const Scenario& sc) {
  return {sc.output.contacts, sc.output.double_precision};
}

// A blown-up run (a time step far too large for the contacts, say) stops with an error
// instead of writing NaN snapshots (on every rank: the ranks agree).
void check_finite(const Simulation& sim) {
  const System& s = sim.system();
  std::string what;
  for (std::size_t i = 0; i < s.size() && what.empty(); ++i)
    if (!s.ghost(i) &&
        (!std::isfinite(s.x[i].x) || !std::isfinite(s.x[i].y) || !std::isfinite(s.x[i].z) ||
         !std::isfinite(s.v[i].x) || !std::isfinite(s.v[i].y) || !std::isfinite(s.v[i].z)))
      what = "particle " + std::to_string(s.id[i]);
  if (!sim.communicator().any(!what.empty())) return;
  throw Error("step " + std::to_string(sim.step_count()),
              (what.empty() ? std::string("a particle on another rank") : what) +
                  " has a non-finite position or velocity (the simulation blew up)");
}

// The LIGGGHTS-style thermo line printed with each snapshot: time, kinetic energy, contacts,
// the largest overlap relative to the smaller diameter, the gas solver's state and the rate.
void print_thermo(const Simulation& sim, const Thermo& th, double rate) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "sim: t %.4f s  KE %.4g J  contacts %ld  max overlap %.3g d  %.3g particle-steps/s",
                sim.time(), th.kinetic_energy, th.contacts, th.max_overlap, rate);
  std::string line = buf;
  if (sim.gas().name() != "none") {
    const GasStatus g = sim.gas().status();
    std::snprintf(buf, sizeof buf, "  gas: cg %d it, continuity %.2g, mean eps %.4f, lost %.3g m3",
                  g.iterations, g.continuity, g.mean_eps, g.lost_volume);
    line += buf;
  }
  std::cerr << line << "\n";
}

// Collective: the checkpoint of the current state (rank 0 writes it).
void checkpoint(RunStore* store, const Simulation& sim, long snapshots) {
  const GatheredState g = sim.gather(nullptr);
  if (store) store->checkpoint(sim, g, snapshots);
}

std::string to_string(const std::vector<char>& v) {
  return {v.begin(), v.end()};
}

// Rank 0's string on every rank.
std::string broadcast(const Communicator& comm, const std::string& s) {
  std::vector<char> v(s.begin(), s.end());
  comm.broadcast(v);
  return to_string(v);
}

// A failure after a checkpoint keeps it (RunStore::discard): the error says how to go on.
// A value out of the deterministic sums' range (sim/parallel/fixed_sum.hpp) is a run that
// diverged: said as such, naming the run ("gas: Us: a term out of range" named nothing). A
// resumption would diverge again, so none is suggested.
Error diverged(const std::range_error& e, const RunOptions& opt) {
  return Error(opt.output.string(),
               std::string("the run diverged (") + e.what() +
                   "): a time step too long for the contact stiffness or the gas (run.dt, "
                   "gas.dt), a gas far above fluidization (gas.U_over_Umf), or particles "
                   "overlapping at the start");
}

// A failure after a checkpoint keeps it (RunStore::discard): the error says how to go on.
[[noreturn]] void rethrow_resumable(const RunStore* store, const RunOptions& opt) {
  try {
    throw;
  } catch (const Error& e) {
    if (!store || !store->resumable()) throw;
    throw Error(e.where(), e.reason() + "; the checkpoints are kept in " +
                               RunStore::parts_dir(opt.output).string() +
                               ": continue with `sim run --resume " + opt.output.string() + "`");
  } catch (const std::range_error& e) {
    throw diverged(e, opt);
  }
}

// The time loop. A failure (an exception) removes only what came after the last checkpoint.
RunReport advance(const Scenario& sc, Simulation& sim, RunStore* store, long snapshots,
                  const RunOptions& opt) {
  // One flag with the CLI's (core/interrupt.hpp); the loop reads it at the end of each step.
  install_interrupt_handlers(InterruptSignals::StopAtCheckpoint);
  const SnapshotOptions so = snapshot_options(sc);
  const long every = sc.output.snapshot_every, ck = sc.output.checkpoint_every;
  const Communicator& comm = sim.communicator();
  const bool quiet = opt.quiet || !comm.root();
  RunReport rep;
  rep.particles = sim.global_size();
  try {
    Progress progress("sim", sc.steps - sim.step_count(), quiet, "steps");
    progress.let_caller_handle_interrupts();
    const auto t0 = std::chrono::steady_clock::now();
    const double gas0 = sim.phase_times().gas;
    const long first = sim.step_count();
    while (sim.step_count() < sc.steps) {
      const long next = sim.step_count() + 1;
      const bool snap = next % every == 0 || next == sc.steps;
      if (snap) {
        ContactStats st;
        sim.step(&st);
        check_finite(sim);
        const GatheredState g = sim.gather(&st);
        if (store) write_snapshot(store->segment(), snapshots, sim, g, so);
        ++snapshots;
        const Thermo th = sim.thermo(st);
        if (!quiet) {
          const double wall =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          print_thermo(sim, th,
                       wall > 0 ? static_cast<double>(next - first) *
                                      static_cast<double>(rep.particles) / wall
                                : 0.0);
        }
      } else {
        sim.step();
      }
      if (opt.on_step) opt.on_step(sim);
      progress.advance();
      // Every rank stops at the same step (mpirun forwards the signal to all of them).
      int sig = interrupt_signal();
      if (comm.parallel()) sig = static_cast<int>(comm.max(static_cast<double>(sig)));
      if (sig && next < sc.steps) {
        checkpoint(store, sim, snapshots);
        rep.signal = sig;
        break;
      }
      if (ck > 0 && next % ck == 0 && next < sc.steps) checkpoint(store, sim, snapshots);
    }
    rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long done = sim.step_count() - first;
    rep.particle_steps_per_s =
        rep.wall_seconds > 0
            ? static_cast<double>(done) * static_cast<double>(rep.particles) / rep.wall_seconds
            : 0;
    rep.step = sim.step_count();
    rep.time = sim.time();
    rep.ranks = comm.size();
    rep.gas_seconds = comm.max(sim.phase_times().gas - gas0);
    if (sim.gas().name() == "none") rep.gas_seconds = 0;
    rep.migrations = sim.migrations();
    rep.ghosts = static_cast<long>(comm.sum(static_cast<std::int64_t>(sim.ghost_size())));
    rep.columns = sim.decomposition_grid()[0];
    rep.rows = sim.decomposition_grid()[1];
    rep.snapshots = snapshots;
    if (rep.signal) return rep;
    progress.finish();
    // Collective: the final state, kept in the run file so that the run can be extended.
    const GatheredState final_state = sim.gather(nullptr);
    if (store)
      store->finish(sim, final_state, rep.particles, snapshots, so, opt.quiet, opt.outputs,
                    opt.before_commit);
    comm.barrier();  // the run is complete when rank 0 has written it
    rep.completed = true;
  } catch (...) {
    if (store) store->discard();
    rethrow_resumable(store, opt);
  }
  return rep;
}

}  // namespace

RunReport run_scenario(const Scenario& sc, const RunOptions& opt) {
  const Communicator& comm = opt.comm;
  Provenance prov = opt.provenance;
  prov.extra["scenario"] = sc.text;
  prov.extra["scenario_overrides"] = sc.overrides_text();
  // Lock the run and refuse to clobber an interrupted one before spending time on the packing.
  // Rank 0 alone touches files; it prepares the packing and hands the particles out at the
  // first neighbour-list build.
  std::optional<RunStore> store;
  if (comm.root()) store.emplace(RunStore::create(opt.output, sc, prov));
  long snapshots = 0;
  std::optional<Simulation> simulation;
  bool from_cache = false;
  try {
    System particles;
    ContactHistory history;
    if (comm.root()) {
      Packing packing = prepare_packing(sc, {opt.cache_dir, opt.quiet});
      from_cache = packing.from_cache;
      // Moved, not copied: the packing's arrays would otherwise stay allocated for the run.
      particles = system_from_packing(std::move(packing.particles), sc);
      history = std::move(packing.history);
    }
    simulation.emplace(build_simulation(sc, std::move(particles), std::move(history), {{}, comm}));
    Simulation& sim = *simulation;
    ContactStats st;
    sim.setup(&st);
    const GatheredState g = sim.gather(&st);
    if (store) {
      H5Writer& seg = store->segment();
      write_particle_constants(seg, sim, g);
      write_snapshot(seg, snapshots, sim, g, snapshot_options(sc));
    }
    ++snapshots;
    checkpoint(store ? &*store : nullptr, sim, snapshots);  // step 0: a run can always resume
    if (opt.on_step) opt.on_step(sim);
  } catch (const std::range_error& e) {
    if (store) store->discard();
    throw diverged(e, opt);
  } catch (...) {
    if (store) store->discard();
    throw;
  }
  RunReport rep = advance(sc, *simulation, store ? &*store : nullptr, snapshots, opt);
  rep.packing_from_cache = from_cache;
  return rep;
}

namespace {

// The overrides with run.duration = `until` after the user's (before the two that with_umf
// appended, which umf_attributes_of_parts expects last).
std::string with_duration(const std::string& scenario, const std::string& where,
                          const std::string& overrides, double until) {
  std::vector<std::string> v = split_overrides(overrides);
  const Scenario sc = parse_scenario(scenario, where, v);
  // The shortest text that reads back as `until` ("0.06", not "0.059999999999999998").
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, until);
  const bool umf_pair = sc.umf.source != "given" && v.size() >= 2;
  v.insert(umf_pair ? v.end() - 2 : v.end(), "run.duration=" + std::string(buf, r.ptr));
  std::string out;
  for (const auto& o : v) out += o + "\n";  // as Scenario::overrides_text
  return out;
}

}  // namespace

RunReport resume_run(const RunOptions& opt) {
  const Communicator& comm = opt.comm;
  std::optional<RunStore> store;
  std::string scenario, overrides, where = opt.output.string();
  long extending = 0;
  if (comm.root()) {
    extending = opt.until > 0 && RunStore::extendable(opt.output) ? 1 : 0;
    store.emplace(extending ? RunStore::extend(opt.output, opt.provenance, opt.quiet)
                            : RunStore::open(opt.output, opt.provenance));
    for (const auto& line : store->repairs()) std::cerr << "sim: warning: " << line << "\n";
    scenario = store->info().scenario;
    overrides = store->info().overrides;
    where = store->checkpoint_file().string();
    if (opt.until > 0) {
      const Scenario now =
          parse_scenario(scenario, where + " (scenario)", split_overrides(overrides));
      const double t = static_cast<double>(store->info().step) * now.dt;
      if (opt.until <= t + 0.5 * now.dt) {
        if (extending) store->discard();
        throw Error("--until " + std::to_string(opt.until),
                    "the run is already at t = " + std::to_string(t) +
                        " s: give a later time to continue to");
      }
      overrides = with_duration(scenario, where + " (scenario)", overrides, opt.until);
      store->set_overrides(overrides);
    }
  }
  scenario = broadcast(comm, scenario);
  overrides = broadcast(comm, overrides);
  where = broadcast(comm, where);
  const Scenario sc = parse_scenario(scenario, where + " (scenario)", split_overrides(overrides));
  Simulation sim = build_simulation(sc, System{}, {}, {{}, comm});
  RunStore::State st;
  std::vector<long> counts(4, 0);  // step, builds, snapshots, extending
  if (store) {
    st = store->read_state(sim);
    counts = {store->info().step, st.builds, store->info().snapshots, extending};
  }
  comm.broadcast(counts);
  // The gas grid is replicated: every rank reads its fields (rank 0 did in read_state, with the
  // particles' frozen terms, which the rebuild then hands out with the particles).
  if (!comm.root()) {
    const H5Reader r(where);
    System none;
    sim.gas().load(r, counts[3] ? "restart/gas" : "gas", none);
  }
  sim.restore(std::move(st.system), st.x_ref, std::move(st.history), counts[0], counts[1]);
  // An extension's first checkpoint is its own, in the parts folder: from then on it resumes
  // like any interrupted run, and the run file it started from is only read.
  if (counts[3]) {
    try {
      checkpoint(store ? &*store : nullptr, sim, counts[2]);
    } catch (...) {
      if (store) store->discard();
      throw;
    }
  }
  return advance(sc, sim, store ? &*store : nullptr, counts[2], opt);
}

}  // namespace gd::sim
