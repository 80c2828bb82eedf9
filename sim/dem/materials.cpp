#include "sim/dem/materials.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gd::sim {

double damping_beta(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

PairCoefficients pair_coefficients(const ParticleType& a, const ParticleType& b, double e,
                                   double mu) {
  PairCoefficients c;
  const auto inv_e = [](const ParticleType& t) {
    return (1 - t.poisson_ratio * t.poisson_ratio) / t.youngs_modulus;
  };
  const auto inv_g = [](const ParticleType& t) {
    return 2 * (2 - t.poisson_ratio) * (1 + t.poisson_ratio) / t.youngs_modulus;
  };
  c.e_star = 1.0 / (inv_e(a) + inv_e(b));
  c.g_star = 1.0 / (inv_g(a) + inv_g(b));
  c.restitution = e;
  c.beta = damping_beta(e);
  c.mu = mu;
  return c;
}

Materials::Materials(std::vector<ParticleType> types, int wall_type, Mixing mixing,
                     const std::vector<PairOverride>& overrides)
    : types_(std::move(types)), wall_type_(wall_type) {
  const int n = count();
  table_.resize(static_cast<std::size_t>(n * n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const ParticleType& a = types_[static_cast<std::size_t>(i)];
      const ParticleType& b = types_[static_cast<std::size_t>(j)];
      double e = mixing == Mixing::Min ? std::min(a.restitution, b.restitution)
                                       : 0.5 * (a.restitution + b.restitution);
      double mu = mixing == Mixing::Min ? std::min(a.friction, b.friction)
                                        : 0.5 * (a.friction + b.friction);
      for (const auto& o : overrides)
        if ((o.a == i && o.b == j) || (o.a == j && o.b == i)) {
          if (o.restitution) e = *o.restitution;
          if (o.friction) mu = *o.friction;
        }
      table_[static_cast<std::size_t>(i * n + j)] = pair_coefficients(a, b, e, mu);
    }
}

double rayleigh_time(const ParticleType& t) {
  const double g = t.youngs_modulus / (2 * (1 + t.poisson_ratio));
  return std::numbers::pi * 0.5 * t.diameter * std::sqrt(t.density / g) /
         (0.1631 * t.poisson_ratio + 0.8766);
}

double hertz_contact_time(double m_star, double r_star, double e_star, double v) {
  // δ_max = (15 m* v² / (16 E* √R*))^(2/5); t_c = 2.94328 δ_max / v, where
  // 2.94328 = 2 ∫₀¹ dx / √(1 − x^(5/2)).
  const double d_max = std::pow(15 * m_star * v * v / (16 * e_star * std::sqrt(r_star)), 0.4);
  return 2.94328 * d_max / v;
}

}  // namespace gd::sim
