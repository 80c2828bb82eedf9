#include "sim/gas/gas_factory.hpp"

#include "core/error.hpp"
#include "core/suggest.hpp"
#include "sim/gas/no_gas.hpp"
#include "sim/gas/vans_gas.hpp"

namespace gd::sim {

const std::vector<std::string>& gas_model_names() {
  static const std::vector<std::string> names{"none", "vans"};
  return names;
}

std::unique_ptr<GasCoupling> make_gas(const GasSettings& gs, const Box& box, double dem_dt) {
  if (gs.model == "none") return std::make_unique<NoGas>();
  if (gs.model == "vans") return std::make_unique<VansGas>(gs, box, dem_dt);
  throw Error("gas.model", "unknown gas model \"" + gs.model +
                               "\" (known: " + quoted_names(gas_model_names()) + ")");
}

}  // namespace gd::sim
