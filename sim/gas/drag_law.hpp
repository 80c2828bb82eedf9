#pragma once
// Drag closures behind one small interface (one file per law): the drag on a particle is
// F = V_p β (u_f − v_p) with u_f the interstitial gas velocity at the particle; β is what a law
// gives. Model A convention (docs/gas-solver.md): the fluid sees exactly this force through Ksl.
#include <string>

namespace gd::sim {

struct DragInput {
  double eps;        // void fraction at the particle (after any clamp)
  double diameter;   // [m]
  double slip;       // |u_f − v_p| [m/s]
  double density;    // gas density [kg/m³]
  double viscosity;  // gas dynamic viscosity [Pa s]
};

class DragLaw {
 public:
  virtual ~DragLaw() = default;
  virtual std::string name() const = 0;
  // β [kg m⁻³ s⁻¹] such that F = V_p β (u_f − v_p).
  virtual double beta(const DragInput& in) const = 0;
};

}  // namespace gd::sim
