#include "sim/dem/integrator.hpp"

namespace gd::sim {

void VelocityVerlet::initial(System& s, double dt, int threads) {
  const auto n = static_cast<long>(s.size());
  const double half = 0.5 * dt;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long i = 0; i < n; ++i) {
    const double hm = half * s.inv_mass[i];
    s.v[i] += hm * s.f[i];
    s.x[i] += dt * s.v[i];
    s.omega[i] += (half * s.inv_inertia[i]) * s.torque[i];
  }
}

void VelocityVerlet::final(System& s, double dt, int threads) {
  const auto n = static_cast<long>(s.size());
  const double half = 0.5 * dt;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long i = 0; i < n; ++i) {
    s.v[i] += (half * s.inv_mass[i]) * s.f[i];
    s.omega[i] += (half * s.inv_inertia[i]) * s.torque[i];
  }
}

}  // namespace gd::sim
