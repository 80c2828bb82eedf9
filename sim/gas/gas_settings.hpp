#pragma once
// The [gas] section of a scenario (README `## sim` lists the keys; docs/gas-solver.md the
// choices behind the defaults, which are the paper's and CFDEM's).
#include <string>

namespace gd::sim {

struct GasSettings {
  std::string model = "none";  // "none" | "vans"
  double U = 0;                // superficial inlet velocity [m/s] (from U_over_Umf × Umf if given)
  double U_over_Umf = 0;       // 0 = U given directly
  double Umf = 0;              // [m/s], needed with U_over_Umf
  double density = 1.2;        // [kg/m³]
  double viscosity = 1.8e-5;   // dynamic [Pa s]
  double cell_size = 0.005;    // [m]
  double dt = 1e-4;            // CFD time step [s], a whole number of DEM steps
  int coupling_interval = 0;   // DEM steps between couplings; 0 = dt / DEM dt
  std::string drag = "koch_hill";
  std::string void_fraction = "divided";
  double alpha_min = 0.1;
  double eps_clamp = 0.4;     // ε used by the drag law is max(ε, eps_clamp); 0 = none
  double tolerance = 1e-8;    // pressure CG, relative residual
  int max_iterations = 2000;  // pressure CG
  std::string preconditioner = "multigrid";  // pressure CG: "multigrid" | "ic"
  bool two_way = true;                       // false: the gas does not feel the particles (Ksl = 0)
};

}  // namespace gd::sim
