#include "sim/gas/koch_hill_drag.hpp"

#include <cmath>

namespace gd::sim {

double KochHillDrag::f0(double eps) {
  const double phi = 1 - eps;
  if (phi >= 0.4) return 10 * phi / (eps * eps * eps);
  // φ ln φ → 0 as φ → 0 (a lone particle in a cell); CFDEM adds SMALL to φ for the same reason.
  const double plogp = phi > 0 ? phi * std::log(phi) : 0.0;
  return (1 + 3 * std::sqrt(phi / 2) + (135.0 / 64.0) * plogp + 16.14 * phi) /
         (1 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi * phi * phi);
}

double KochHillDrag::f3(double eps) {
  const double phi = 1 - eps;
  // ε⁵ by multiplication: std::pow is a libm call per particle and coupling.
  const double e2 = eps * eps;
  return 0.0673 + 0.212 * phi + 0.0232 / (e2 * e2 * eps);
}

double KochHillDrag::beta(const DragInput& in) const {
  const double nu = in.viscosity / in.density;
  const double re = in.diameter * in.eps * in.slip / nu;
  return 18 * in.viscosity * in.eps * in.eps * (f0(in.eps) + 0.5 * f3(in.eps) * re) /
         (in.diameter * in.diameter);
}

}  // namespace gd::sim
