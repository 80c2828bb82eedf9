#pragma once
// The coupled simulation's main loop (DEM + gas): Newton's second law for every particle, eq. (1)
// of the paper,
//   m_i ẍ_i = F_c,i + F_fp,i + m_i g,
// integrated by velocity Verlet (dt 1e-5 s), in the vibrating container's frame (g → g_eff(t),
// sim/dem/vibration.hpp). Each part is a small interface: neighbor search, contact law, walls
// (sim/dem/), gas coupling (sim/gas/); this floor sits above both.
#include <array>
#include <memory>
#include <string>

#include "sim/dem/contact_model.hpp"
#include "sim/dem/dem_settings.hpp"
#include "sim/dem/materials.hpp"
#include "sim/dem/neighbor_list.hpp"
#include "sim/dem/neighbor_search.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/vibration.hpp"
#include "sim/dem/walls.hpp"
#include "sim/gas/gas_coupling.hpp"
#include "sim/parallel/communicator.hpp"

namespace gd::sim {

class Decomposition;

// Wall-clock seconds spent in each part of the step (for the benchmark's breakdown).
struct PhaseTimes {
  double integrate = 0, neighbors = 0, gas = 0, contacts = 0, body = 0;
  double total() const { return integrate + neighbors + gas + contacts + body; }
};

// The whole state in id order on rank 0 (what snapshots, checkpoints and run.h5 store), made
// by Simulation::gather(); empty on the other ranks.
struct GatheredState {
  System system;            // id order
  std::vector<Vec3> x_ref;  // positions at the last neighbour-list build, id order
  ContactHistory history;   // non-zero histories, sorted by ids
  // With stats: per particle (id order), and the touching contacts sorted by ids (b = −1 − wall
  // index for walls) with their normal force.
  std::vector<std::int32_t> coordination;
  std::vector<double> fn_sum;
  std::vector<std::int32_t> contact_pairs;
  std::vector<double> contact_fn;
};

// Run-wide figures of the thermo line (sums over ranks: diagnostics, their last bits depend on
// the rank count).
struct Thermo {
  double kinetic_energy = 0;  // [J]
  long contacts = 0;
  double max_overlap = 0;  // relative to the smaller diameter
};

class Simulation {
 public:
  // `history`: tangential histories (by id) the particles start with, e.g. from a packing.
  Simulation(System s, Materials materials, WallSet walls, DemSettings settings,
             std::unique_ptr<GasCoupling> gas = nullptr, ContactHistory history = {});
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Builds the neighbor list and the forces of the initial state, as LIGGGHTS' setup does:
  // the stored histories are neither advanced, projected nor Coulomb-capped (with `stats`,
  // the contact figures). Called by the first step() if not called before.
  void setup(ContactStats* stats = nullptr);
  // One DEM step; with `stats`, also the per-contact figures of the new state.
  void step(ContactStats* stats = nullptr);
  void run(long steps);

  long step_count() const { return step_; }
  double time() const { return static_cast<double>(step_) * settings_.dt; }
  const DemSettings& settings() const { return settings_; }
  DemSettings& settings() { return settings_; }
  const System& system() const { return sys_; }
  System& system() { return sys_; }
  const NeighborList& neighbors() const { return nl_; }
  const Materials& materials() const { return materials_; }
  const WallSet& walls() const { return walls_; }
  GasCoupling& gas() { return *gas_; }
  const GasCoupling& gas() const { return *gas_; }
  // Gravity in the container frame at time t.
  Vec3 effective_gravity(double t) const;
  // What the gas coupling is told at time t.
  CouplingContext coupling_context(double interval) const;

  // Restores a checkpointed state exactly (collective). `s` (rank 0; empty elsewhere) in any
  // order with its current positions, `x_ref` its positions at the last build (by id), the
  // histories by id: the neighbour list is rebuilt from x_ref (the same pairs in the same order
  // as the original build), then the current positions are put back. The rank count may differ
  // from the run that wrote it.
  void restore(System s, const std::vector<Vec3>& x_ref_by_id, ContactHistory history, long step,
               long builds);
  // Runs on the ranks of `comm` (before setup()); the serial world by default.
  void set_communicator(Communicator comm);
  const Communicator& communicator() const { return comm_; }
  // Collective: the state on rank 0 (`stats` for the per-contact figures, when given).
  GatheredState gather(const ContactStats* stats) const;
  // Collective: the thermo figures over all ranks.
  Thermo thermo(const ContactStats& stats) const;
  // Particles over all ranks, and those owned here.
  std::size_t global_size() const;
  std::size_t owned_size() const;
  // Ghost particles held here (0 on one rank).
  std::size_t ghost_size() const;
  // Collective: particles that changed rank at neighbour-list rebuilds so far, over all ranks.
  long migrations() const;
  // Columns × rows of the decomposition's blocks ({1, 1} on one rank).
  std::array<int, 2> decomposition_grid() const;
  // Replaces the particles (packing preparation); forgets the neighbor list.
  void reset_particles(System s, ContactHistory history = {});
  ContactHistory history() const { return nl_.export_history(sys_); }
  const ContactModel& contact_model() const { return *contacts_; }
  std::size_t bytes() const;
  const PhaseTimes& phase_times() const { return times_; }
  void reset_phase_times() { times_ = {}; }

 private:
  void rebuild();
  void fit_fluid_terms();
  int threads() const;
  void forces(double history_dt, ContactStats* stats);

  System sys_;
  Materials materials_;
  WallSet walls_;
  DemSettings settings_;
  std::unique_ptr<NeighborSearch> search_;
  std::unique_ptr<ContactModel> contacts_;
  std::unique_ptr<GasCoupling> gas_;
  NeighborList nl_;
  ContactHistory pending_history_;
  Communicator comm_;
  std::unique_ptr<Decomposition> decomp_;
  long step_ = 0;
  bool ready_ = false;
  PhaseTimes times_;
};

}  // namespace gd::sim
