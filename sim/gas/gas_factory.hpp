#pragma once
// Picks the gas coupling a scenario's [gas] section asks for (ExaMiniMD-style module choice).
#include <memory>
#include <string>
#include <vector>

#include "sim/dem/walls.hpp"
#include "sim/gas/gas_coupling.hpp"
#include "sim/gas/gas_settings.hpp"

namespace gd::sim {

// The names make_gas knows, for validation and messages.
const std::vector<std::string>& gas_model_names();
// "none" → NoGas, "vans" → VansGas on a grid covering `box`.
std::unique_ptr<GasCoupling> make_gas(const GasSettings& gs, const Box& box, double dem_dt);

}  // namespace gd::sim
