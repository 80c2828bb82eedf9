#pragma once
// Incompressible volume-averaged Navier–Stokes, model A (eqs. (2)–(3) of the paper, as CFDEM's
// cfdemSolverPiso solves them), on the staggered grid of sim/gas/gas_grid.hpp:
//   ε^n (u − u^n)/Δt + (εu·∇)u − ∇·(εν∇u) + (Ksl/ρ) u = −ε∇p + (Ksl/ρ) Us,   ∇·(ε u) = 0,
// p kinematic (p/ρ, relative to the outlet). Advection and viscosity are explicit (van Leer TVD
// upwinding, central diffusion), the exchange term Ksl is implicit on the diagonal, and one
// projection with Γ = ε²/A (A = ε^n/Δt + Ksl/ρ) gives u^{n+1}: with A diagonal and the rest
// explicit, one pressure solve satisfies the discrete equations exactly (docs/gas-solver.md).
// Boundaries (TABLE II): inlet y = 0 with u = (0, U, 0), ε = 1, zero-gradient p; outlet y = H with
// p = 0 and zero-gradient u; the four side walls full slip.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/dem/vec3.hpp"
#include "sim/gas/gas_columns.hpp"
#include "sim/gas/gas_grid.hpp"

namespace gd::sim {

struct FlowSettings {
  double density = 1.2;       // ρ_f [kg/m³]
  double viscosity = 1.8e-5;  // μ_f [Pa s]
  double inlet_velocity = 0;  // U, superficial = interstitial at the inlet (ε = 1) [m/s]
  double tolerance = 1e-8;    // CG: relative residual of the pressure equation
  // CG's preconditioner: "multigrid" (one V-cycle, sim/gas/multigrid_preconditioner.hpp) or
  // "ic" (Eigen's incomplete Cholesky).
  std::string preconditioner = "multigrid";
  int max_iterations = 2000;  // CG
};

struct FlowStepInfo {
  int iterations = 0;
  double solver_error = 0;  // CG's relative residual
  double continuity = 0;    // max over cells |Σ_faces ε_f u_f S| Δt / V
};

class VansSolver {
 public:
  VansSolver(GasGrid grid, FlowSettings settings);
  ~VansSolver();
  VansSolver(VansSolver&&) noexcept;
  VansSolver& operator=(VansSolver&&) noexcept;

  const GasGrid& grid() const { return grid_; }
  const FlowSettings& settings() const { return settings_; }
  void set_inlet_velocity(double u) { settings_.inlet_velocity = u; }
  // Divides the work of step() over comm's ranks by x-columns (sim/gas/gas_columns.hpp); the
  // results are those of one rank, bit for bit. Needs the multigrid preconditioner.
  void distribute(const Communicator& comm);
  const GasColumns& columns() const { return cols_; }

  // Cell fields the coupling sets before each step: ε^{n+1}, ε^n, Ksl and Us.
  std::vector<double> eps, eps_old, ksl;
  std::vector<Vec3> us;
  // Face velocities (interstitial), one array per direction, and cell pressure.
  std::array<std::vector<double>, 3> u;
  std::vector<double> p;

  // Plug flow: u_y ε_f = U on every y face, u_x = u_z = 0, p = 0 (continuity holds exactly).
  void initialize_plug_flow();
  FlowStepInfo step(double dt);

  // Cell-centre values for the particle forces (previous step's solution).
  Vec3 cell_velocity(std::size_t c) const;
  Vec3 pressure_gradient(std::size_t c) const;  // ∇p [m/s²] (kinematic)
  Vec3 viscous_term(std::size_t c) const;       // ∇·(εν∇u) [m/s²] of the last step
  // Superficial flux through a face, ε_f u_f S [m³/s].
  double face_flux(int d, std::size_t f) const;
  double face_eps(int d, int i, int j, int k) const;
  // Max over cells of |Σ outward fluxes| Δt / V for the current fields (over the x-columns
  // [i0, i1); all by default).
  double continuity_residual(double dt, int i0 = 0, int i1 = -1) const;
  // ∇·(εν∇u) on the faces from the last step (checkpointed: the next coupling reads it).
  std::array<std::vector<double>, 3>& viscous_faces() { return visc_; }
  const std::array<std::vector<double>, 3>& viscous_faces() const { return visc_; }

 private:
  struct Pressure;
  double get(int d, int i, int j, int k) const;
  double face_eps_of(const std::vector<double>& e, int d, int i, int j, int k) const;
  // On the faces normal to d whose x-index is in [i0, i1).
  void explicit_terms(std::vector<double>& e, std::vector<double>& visc, int d, int i0,
                      int i1) const;

  GasGrid grid_;
  FlowSettings settings_;
  GasColumns cols_;
  std::array<std::vector<double>, 3> visc_;             // ∇·(εν∇u) on faces, last step
  std::array<std::vector<double>, 3> flux_old_, epsf_;  // scratch of step()
  std::unique_ptr<Pressure> pressure_;
};

}  // namespace gd::sim
