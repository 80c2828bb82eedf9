#include "sim/dem/energy.hpp"

#include <cmath>

namespace gd::sim {

namespace {

void add_contact(Energy& e, const PairCoefficients& c, double delta, double r_star, Vec3 xi) {
  const double a = std::sqrt(r_star * delta);
  e.normal_elastic += 8.0 / 15.0 * c.e_star * std::sqrt(r_star) * std::pow(delta, 2.5);
  e.tangential_elastic += 0.5 * c.kt_c * a * norm2(xi);
}

}  // namespace

Energy energy(const System& s, const NeighborList& nl, const WallSet& walls, const Materials& m,
              Vec3 gravity) {
  Energy e;
  for (std::size_t i = 0; i < s.size(); ++i) {
    e.translational += 0.5 * s.mass[i] * norm2(s.v[i]);
    e.rotational += 0.5 * 0.4 * s.mass[i] * s.radius[i] * s.radius[i] * norm2(s.omega[i]);
    e.gravitational -= s.mass[i] * dot(gravity, s.x[i]);
  }
  if (!nl.built_for(s)) return e;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(nl.partner[static_cast<std::size_t>(k)]);
      const double rs = s.radius[i] + s.radius[j];
      const double r = norm(s.x[i] - s.x[j]);
      if (r >= rs) continue;
      add_contact(e, m.pair(s.type[i], s.type[j]), rs - r, s.radius[i] * s.radius[j] / rs,
                  nl.history[static_cast<std::size_t>(k)]);
    }
    for (auto k = nl.wall_offset[i]; k < nl.wall_offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const double d = walls[static_cast<std::size_t>(nl.wall_index[uk])].distance(s.x[i]);
      if (d >= s.radius[i]) continue;
      add_contact(e, m.pair(m.wall_type(), s.type[i]), s.radius[i] - d, s.radius[i],
                  nl.wall_history[uk]);
    }
  }
  return e;
}

}  // namespace gd::sim
