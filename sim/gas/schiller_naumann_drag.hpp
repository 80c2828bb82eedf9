#pragma once
// Schiller–Naumann single-sphere drag: C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44
// above, Re = d |u_f − v_p| / ν; F = ½ ρ C_d (π d²/4) |u_f − v_p| (u_f − v_p), so
// β = (3/4) ρ C_d |u_f − v_p| / d. No void-fraction correction: it is the dilute reference
// law of the single-particle check (MFiX DEM06, docs/gas-solver.md).
#include "sim/gas/drag_law.hpp"

namespace gd::sim {

class SchillerNaumannDrag : public DragLaw {
 public:
  std::string name() const override { return "schiller_naumann"; }
  double beta(const DragInput& in) const override;
};

}  // namespace gd::sim
