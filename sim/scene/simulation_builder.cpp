#include "sim/scene/simulation_builder.hpp"

#include "sim/gas/gas_factory.hpp"

namespace gd::sim {

Simulation build_simulation(const Scenario& sc, System particles, ContactHistory history,
                            const BuildOptions& options) {
  Simulation sim(std::move(particles), sc.materials(), options.walls ? *options.walls : sc.walls(),
                 sc.dem_settings(), make_gas(sc.gas, sc.box, sc.dt), std::move(history));
  sim.set_communicator(options.comm);
  return sim;
}

}  // namespace gd::sim
