#pragma once
// TABLE I of the paper (Metzger, McLaren et al.), "Particle properties": the one place its
// numbers live. The simulator's default particle types, the tracker's particle sizes, the
// synthetic footage and the tests and benchmarks all take them from here
// (docs/architecture.md, Simulator physics).
namespace gd::table_one {

struct Particles {
  const char* name;
  double diameter_m;
  double density_kg_m3;
  double youngs_modulus_pa;
  double poisson_ratio;
  double restitution;
  double friction;
  double umf_m_s;  // minimum fluidization velocity (non-vibrated bed)
};

// Simulation column.
inline constexpr Particles kSimulationBulk{"bulk", 1.7e-3, 2500, 5e6, 0.2, 0.88, 0.47, 1.11};
inline constexpr Particles kSimulationDroplet{"droplet", 1.1e-3, 6000, 5e6, 0.3, 0.7, 0.38, 1.22};
// Experiment column (mean values; the paper gives ± 0.06 mm on the diameters).
inline constexpr Particles kExperimentBulk{"bulk", 1.7e-3, 2500, 63e6, 0.2, 0.88, 0.47, 0.92};
inline constexpr Particles kExperimentDroplet{"droplet", 1.1e-3, 6000, 210e6, 0.3, 0.7, 0.38, 0.90};

}  // namespace gd::table_one
