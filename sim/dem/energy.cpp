#include "sim/dem/energy.hpp"

namespace gd::sim {

Energy energy(const System& s, const NeighborList& nl, const WallSet& walls, const Materials& m,
              const ContactModel& law, Vec3 gravity) {
  Energy e;
  for (std::size_t i = 0; i < s.size(); ++i) {
    e.translational += 0.5 * s.mass[i] * norm2(s.v[i]);
    e.rotational += 0.5 * 0.4 * s.mass[i] * s.radius[i] * s.radius[i] * norm2(s.omega[i]);
    e.gravitational -= s.mass[i] * dot(gravity, s.x[i]);
  }
  if (!nl.built_for(s)) return e;
  const ElasticEnergy c = law.elastic_energy(s, nl, walls, m);
  e.normal_elastic = c.normal;
  e.tangential_elastic = c.tangential;
  return e;
}

}  // namespace gd::sim
