#pragma once
// Small DEM set-ups shared by the physics tests.
#include <vector>

#include "core/table_one.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/dem/materials.hpp"

namespace gd::sim::test {

// TABLE I, simulation column (core/table_one.hpp).
inline ParticleType type_from(const gd::table_one::Particles& p) {
  return {p.name,          p.diameter_m,  p.density_kg_m3, p.youngs_modulus_pa,
          p.poisson_ratio, p.restitution, p.friction};
}
inline ParticleType bulk_type() {
  return type_from(gd::table_one::kSimulationBulk);
}
inline ParticleType droplet_type() {
  return type_from(gd::table_one::kSimulationDroplet);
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
