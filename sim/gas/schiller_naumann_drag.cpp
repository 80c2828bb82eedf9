#include "sim/gas/schiller_naumann_drag.hpp"

#include <cmath>

namespace gd::sim {

double SchillerNaumannDrag::beta(const DragInput& in) const {
  const double nu = in.viscosity / in.density;
  const double re = in.diameter * in.slip / nu;
  // C_d |slip| stays finite as Re → 0: 24 ν / d (1 + 0.15 Re^0.687).
  const double cd_slip =
      re < 1000 ? 24 * nu / in.diameter * (1 + 0.15 * std::pow(re, 0.687)) : 0.44 * in.slip;
  return 0.75 * in.density * cd_slip / in.diameter;
}

}  // namespace gd::sim
