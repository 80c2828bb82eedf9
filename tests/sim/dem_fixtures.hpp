#pragma once
// Small DEM set-ups shared by the physics tests.
#include <vector>

#include "sim/dem/materials.hpp"
#include "sim/dem/simulation.hpp"

namespace gd::sim::test {

// TABLE I, simulation column.
inline ParticleType bulk_type() {
  return {"bulk", 1.7e-3, 2500, 5e6, 0.2, 0.88, 0.47};
}
inline ParticleType droplet_type() {
  return {"droplet", 1.1e-3, 6000, 5e6, 0.3, 0.7, 0.38};
}

inline Materials materials(std::vector<ParticleType> types, int wall_type = 0) {
  return Materials(std::move(types), wall_type, Mixing::Min, {});
}

inline DemSettings no_gravity(double dt = 1e-5) {
  DemSettings d;
  d.dt = dt;
  d.gravity = {0, 0, 0};
  d.skin = 0.34e-3;
  return d;
}

}  // namespace gd::sim::test
