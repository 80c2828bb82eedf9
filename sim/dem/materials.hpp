#pragma once
// Particle types (TABLE I, simulation column) and the per-type-pair material figures every
// contact law starts from (E*, G*, β, e, μ; docs/architecture.md, Simulator physics), computed
// once so the force loop does a table lookup; each law turns them into its own constants
// (normal_hertz.hpp, normal_hooke.hpp).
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

// One type pair: E* = 1/Σ(1−ν²)/E, G* = 1/Σ 2(2−ν)(1+ν)/E (LIGGGHTS' Yeff, Geff), β of e, and
// the pair's e and μ after mixing and overrides.
struct PairCoefficients {
  double e_star = 0, g_star = 0, beta = 0, restitution = 0, mu = 0;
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
