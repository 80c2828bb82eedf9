#pragma once
// How each particle's volume is shared among the gas cells, and the void fraction that
// follows (eq. (2)'s ε). Two models, as in CFDEM: "divided" puts V_p/29 on each of 29 marker
// points (the centre, and on two shells at 0.62392 R and 0.91790 R six axis points and eight
// diagonal points each), "centre" puts all of V_p in the cell of the centre.
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "sim/dem/system.hpp"
#include "sim/gas/gas_grid.hpp"
#include "sim/parallel/communicator.hpp"

namespace gd::sim {

// Per particle (current order) up to `stride` (cell, fraction of V_p) pairs.
struct ParticleCells {
  int stride = 1;
  std::vector<std::uint8_t> count;
  std::vector<std::uint32_t> cell;
  std::vector<double> weight;
};

class VoidFractionModel {
 public:
  virtual ~VoidFractionModel() = default;
  virtual std::string name() const = 0;
  virtual void weights(const System& s, const GasGrid& g, ParticleCells& out,
                       int threads) const = 0;
};

class DividedVoidFraction : public VoidFractionModel {
 public:
  std::string name() const override { return "divided"; }
  void weights(const System& s, const GasGrid& g, ParticleCells& out, int threads) const override;
  // The 29 marker offsets for a unit radius.
  static const std::vector<Vec3>& markers();
};

class CentreVoidFraction : public VoidFractionModel {
 public:
  std::string name() const override { return "centre"; }
  void weights(const System& s, const GasGrid& g, ParticleCells& out, int threads) const override;
};

// The names make_void_fraction knows ("center" is taken for "centre" too).
const std::vector<std::string>& void_fraction_names();
// "divided" or "centre"; anything else throws gd::Error at gas.void_fraction.
std::unique_ptr<VoidFractionModel> make_void_fraction(const std::string& name);

// V_p = 4/3 π r³, the one expression for the void fraction and the coupling's sums.
inline double particle_volume(double r) {
  return 4.0 / 3.0 * std::numbers::pi * (r * r * r);
}

struct VoidFractionResult {
  double lost_volume = 0;  // solid volume the alpha_min floor dropped [m³]
  long floored_cells = 0;
};

// ε_c = max(1 − Σ_p w_pc V_p / V_c, alpha_min), the sum over the particles owned here and over
// the ranks of `comm`, in fixed point (sim/parallel/fixed_sum.hpp: a quantum of 2^-60 V_c), so
// the result depends neither on the order, the thread count nor the rank count.
VoidFractionResult void_fraction(const System& s, const GasGrid& g, const ParticleCells& pc,
                                 double alpha_min, std::vector<double>& eps,
                                 const Communicator& comm = {});
// The second half of void_fraction(): ε from `solid`, each cell's Σ_p w_pc V_p over all ranks,
// for a caller (VansGas) that sums the solid volume in its own pass over the particles.
VoidFractionResult void_fraction_from_solid(const std::vector<double>& solid, const GasGrid& g,
                                            double alpha_min, std::vector<double>& eps);

}  // namespace gd::sim
