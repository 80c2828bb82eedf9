#pragma once
// The gas side of eq. (1): the fluid–particle force F_fp,i. `VansGas` (sim/gas/vans_gas.hpp)
// is the CFD-DEM solver, `NoGas` the DEM-only stand-in. The DEM loop calls couple() every
// interval() steps with what a gas solver needs to know about the DEM (CouplingContext), and
// apply() every DEM step to refresh System::f_fluid from what the last coupling froze and add
// it to System::f (after the contact and body forces, so F = (F_c + m g) + F_fp): the
// implicit drag K_p (u_f − v_p(t)) with the particle's current velocity, as CFDEM's
// couple/cfd/force/implicit fix does, plus the explicit forces.
#include <string>

#include "core/h5_file.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/vibration.hpp"
#include "sim/dem/walls.hpp"
#include "sim/parallel/communicator.hpp"

namespace gd::sim {

struct CouplingContext {
  double time = 0;      // t [s]: the particles are at x(t)
  double interval = 0;  // time since the previous coupling [s] (T_c; 0 at set-up)
  double dem_dt = 0;    // [s]
  Box box;              // the container (the gas grid covers it)
  Vec3 g_eff;           // gravity in the container frame at t [m/s²]
  Vibration vibration;  // of the container
  int threads = 1;
  // The ranks of a decomposed run: `couple` sums over the particles owned here (not the
  // ghosts, System::ghost) and over the ranks, and freezes the terms of the owned particles
  // only; the grid is replicated.
  Communicator comm;
};

// One line of run feedback (the thermo line's gas columns).
struct GasStatus {
  int iterations = 0;      // pressure CG iterations of the last step
  double continuity = 0;   // max cell |Σ F| Δt / V after the last step
  double lost_volume = 0;  // solid volume dropped by the alpha_min floor [m³]
  double mean_eps = 1;     // over the cells that hold particles
};

class GasCoupling {
 public:
  virtual ~GasCoupling() = default;
  virtual std::string name() const = 0;
  // DEM steps between two couplings (the paper: CFD dt / DEM dt = 1e-4 / 1e-5 = 10).
  virtual int interval() const = 0;
  // Advances the gas to ctx.time given the particles and freezes each particle's force terms
  // until the next coupling. `s` is in the current (cell-sorted) order: use s.id to keep
  // per-particle state.
  virtual void couple(System& s, const CouplingContext& ctx) = 0;
  // Writes F_fp into s.f_fluid for the current velocities and adds it to s.f (every DEM step,
  // after the contact and body forces).
  virtual void apply(System& /*s*/, int /*threads*/) const {}
  virtual GasStatus status() const { return {}; }
  // Checkpoint and snapshot hooks: write and read the solver's own datasets under `group`;
  // `by_id` is the run's particles gathered in id order (their frozen gas terms are the
  // System's, sim/dem/system.hpp). load() fills them in `by_id` where it holds the particles
  // (rank 0); on the other ranks it is empty and only the grid's fields are read.
  virtual void save(H5Writer& /*w*/, const std::string& /*group*/, const System& /*by_id*/) const {}
  virtual void load(const H5Reader& /*r*/, const std::string& /*group*/, System& /*by_id*/) {}
  virtual void write_snapshot(H5Writer& /*w*/, const std::string& /*group*/, const System& /*s*/,
                              bool /*double_precision*/) const {}
};

}  // namespace gd::sim
