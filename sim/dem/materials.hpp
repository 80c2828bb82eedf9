#pragma once
// Particle types (TABLE I, simulation column) and the per-type-pair coefficients of the
// Hertz–Mindlin law (docs/architecture.md, Simulator physics), precomputed once so the force loop
// does a table lookup instead of recomputing E*, G* and β per contact.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gd::sim {

struct ParticleType {
  std::string name;
  double diameter = 0;        // [m]
  double density = 0;         // [kg/m³]
  double youngs_modulus = 0;  // E [Pa]
  double poisson_ratio = 0;   // ν
  double restitution = 0;     // e
  double friction = 0;        // μ
};

// How a pair of different types gets e and μ when the scenario does not set them. LIGGGHTS
// takes them per type pair (peratomtypepair); the paper gives them per type only.
enum class Mixing { Min, Mean };

struct PairOverride {
  int a = 0, b = 0;
  std::optional<double> restitution, friction;
};

// Coefficients of one type pair. With a = √(R*δ) and s = √(a m*):
//   k_n = kn_c a, k_t = kt_c a, γ_n = gn_c s, γ_t = gt_c s   (docs/architecture.md: S_n = 2E*a, S_t
//   = 8G*a, k_n = 4/3 E*a, k_t = S_t, γ = −2√(5/6) β √(S m*))
struct PairCoefficients {
  double kn_c = 0, kt_c = 0, gn_c = 0, gt_c = 0, mu = 0;
  double e_star = 0, g_star = 0, beta = 0, restitution = 0;
};

class Materials {
 public:
  Materials() = default;
  // `wall_type`: the walls have that type's properties (the paper: the bulk's).
  Materials(std::vector<ParticleType> types, int wall_type, Mixing mixing,
            const std::vector<PairOverride>& overrides);

  int count() const { return static_cast<int>(types_.size()); }
  const ParticleType& type(int i) const { return types_[static_cast<std::size_t>(i)]; }
  const std::vector<ParticleType>& types() const { return types_; }
  int wall_type() const { return wall_type_; }
  const PairCoefficients& pair(int a, int b) const {
    return table_[static_cast<std::size_t>(a * count() + b)];
  }
  const std::vector<PairCoefficients>& table() const { return table_; }

 private:
  std::vector<ParticleType> types_;
  int wall_type_ = 0;
  std::vector<PairCoefficients> table_;
};

// β = ln e / √(ln² e + π²)
double damping_beta(double restitution);
PairCoefficients pair_coefficients(const ParticleType& a, const ParticleType& b, double restitution,
                                   double friction);

// Rayleigh time of a type: π R √(ρ/G) / (0.1631 ν + 0.8766), the usual DEM stability scale.
double rayleigh_time(const ParticleType& t);
// Hertz contact duration of an elastic head-on impact at relative speed v:
// t_c = 2.868 (m*² / (R* E*² v))^(1/5) (Johnson, Contact Mechanics, §11.4).
double hertz_contact_time(double m_star, double r_star, double e_star, double v);

}  // namespace gd::sim
