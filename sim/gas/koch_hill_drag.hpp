#pragma once
// Koch–Hill drag as CFDEM's KochHillDrag implements it (the paper's closure; eq. (4)):
// φ = 1 − ε, Re = d ε |u_f − v_p| / ν,
// F0 = [1 + 3√(φ/2) + (135/64) φ ln φ + 16.14 φ] / [1 + 0.681 φ − 8.48 φ² + 8.16 φ³] (φ < 0.4),
// F0 = 10 φ / ε³ otherwise; F3 = 0.0673 + 0.212 φ + 0.0232 / ε⁵;
// β = 18 μ ε² (F0 + ½ F3 Re) / d².
#include "sim/gas/drag_law.hpp"

namespace gd::sim {

class KochHillDrag : public DragLaw {
 public:
  std::string name() const override { return "koch_hill"; }
  double beta(const DragInput& in) const override;
  static double f0(double eps);
  static double f3(double eps);
};

}  // namespace gd::sim
