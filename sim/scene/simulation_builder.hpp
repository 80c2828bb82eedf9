#pragma once
// The one place a Simulation is assembled from a scenario (`sim run`, its resume, the Umf sweep,
// `sim check`'s timing and the packing's settling all come here): the materials and walls of
// the scenario, its DEM settings with the contact law and neighbour search that dem_factory
// picks by name, the gas that gas_factory picks (and with it the drag law and void fraction), on
// the ranks given.
#include <optional>

#include "sim/coupled/simulation.hpp"
#include "sim/dem/contact_history.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/walls.hpp"
#include "sim/parallel/communicator.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

struct BuildOptions {
  // Instead of the scenario's box (the packing settles in an open box with walls of its own).
  std::optional<WallSet> walls;
  // The ranks the run is spread over; the serial world by default.
  Communicator comm;
};

Simulation build_simulation(const Scenario& sc, System particles, ContactHistory history = {},
                            const BuildOptions& options = {});

}  // namespace gd::sim
