#pragma once
// The unresolved CFD-DEM coupling, model A (docs/gas-solver.md): at each coupling the particles
// give the void fraction ε, the mean particle velocity Us and the exchange coefficient Ksl of
// every cell; the particles get, frozen until the next coupling in their own System arrays
// (drag_coefficient, fluid_velocity, explicit_force), their drag coefficient K_p = V_p β and
// the gas velocity u_f at their cell (the drag K_p (u_f − v_p) is re-evaluated every DEM step
// with the current v_p), plus the explicit −V_p ∇p and V_p ∇·τ. Only the drag
// goes back to the gas, through Ksl: the explicit forces live in their own array the gas never
// reads, so model A's double count cannot happen.
#include <memory>
#include <vector>

#include "sim/gas/drag_law.hpp"
#include "sim/gas/gas_coupling.hpp"
#include "sim/gas/gas_settings.hpp"
#include "sim/gas/vans_solver.hpp"
#include "sim/gas/void_fraction.hpp"

namespace gd::sim {

class VansGas : public GasCoupling {
 public:
  // Throws gd::Error `gas.<key>` when the grid does not cover the box or the CFD step does not
  // divide the coupling interval.
  VansGas(const GasSettings& gs, const Box& box, double dem_dt);

  std::string name() const override { return "vans"; }
  int interval() const override { return interval_; }
  void couple(System& s, const CouplingContext& ctx) override;
  void apply(System& s, int threads) const override;
  GasStatus status() const override { return status_; }
  void save(H5Writer& w, const std::string& group, const System& by_id) const override;
  void load(const H5Reader& r, const std::string& group, System& by_id) override;
  void write_snapshot(H5Writer& w, const std::string& group, const System& s,
                      bool double_precision) const override;

  const VansSolver& solver() const { return solver_; }
  VansSolver& solver() { return solver_; }
  const GasGrid& grid() const { return solver_.grid(); }
  const GasSettings& settings() const { return gs_; }
  const DragLaw& drag_law() const { return *drag_; }
  const VoidFractionModel& void_fraction_model() const { return *vf_; }
  // Superficial inlet velocity U (the defluidization sweep steps it down).
  void set_inlet_velocity(double U);
  // Cell fields of the last coupling (ε^{n+1}, Ksl^{n+1}, Us^{n+1}).
  const std::vector<double>& eps_next() const { return eps_next_; }
  const std::vector<double>& ksl_next() const { return ksl_next_; }
  const std::vector<Vec3>& us_next() const { return us_next_; }
  long couplings() const { return couplings_; }
  int substeps() const { return substeps_; }

  // CFDEM's blend between couplings, (1 − τ) prev + τ next.
  static void blend(const std::vector<double>& prev, const std::vector<double>& next, double tau,
                    std::vector<double>& out);
  static void blend(const std::vector<Vec3>& prev, const std::vector<Vec3>& next, double tau,
                    std::vector<Vec3>& out);

 private:
  GasSettings gs_;
  VansSolver solver_;
  std::unique_ptr<DragLaw> drag_;
  std::unique_ptr<VoidFractionModel> vf_;
  int interval_ = 10;
  int substeps_ = 1;  // CFD steps per coupling
  double cfd_dt_ = 1e-4;
  ParticleCells pc_;
  std::vector<double> eps_prev_, eps_next_, ksl_prev_, ksl_next_;
  std::vector<Vec3> us_prev_, us_next_;
  long couplings_ = 0;
  GasStatus status_;
};

}  // namespace gd::sim
