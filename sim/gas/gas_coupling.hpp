#pragma once
// The gas side of eq. (1): the fluid–particle force F_fp,i. The CFD-DEM solver (VANS on 5 mm
// cells, Koch–Hill drag, coupling every 10th DEM step; DESIGN.md, Gas) implements this
// interface; until then `NoGas` stands in. The DEM loop calls couple() every interval() steps
// and keeps the forces it wrote in System::f_fluid until the next call.
#include <string>

#include "core/h5_file.hpp"
#include "sim/dem/system.hpp"

namespace gd::sim {

class GasCoupling {
 public:
  virtual ~GasCoupling() = default;
  virtual std::string name() const = 0;
  // DEM steps between two couplings (CFD dt / DEM dt; the paper: 1e-4 / 1e-5 = 10).
  virtual int interval() const = 0;
  // Advances the gas to time t (container frame) given the particles, and writes each
  // particle's F_fp into s.f_fluid. `s` is in the current (cell-sorted) order: use s.id to keep
  // per-particle state.
  virtual void couple(System& s, double t) = 0;
  // Checkpoint and snapshot hooks: write and read the solver's own datasets under `group`.
  virtual void save(H5Writer& /*w*/, const std::string& /*group*/) const {}
  virtual void load(const H5Reader& /*r*/, const std::string& /*group*/) {}
  virtual void write_snapshot(H5Writer& /*w*/, const std::string& /*group*/) const {}
};

}  // namespace gd::sim
