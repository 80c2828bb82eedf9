#pragma once
// LIGGGHTS' normal model `hooke` (normal_model_hooke.h): a linear spring-dashpot whose constant
// stiffness is the one that gives a Hertzian contact's peak overlap at the characteristic
// velocity V (contact.characteristic_velocity), with the same restitution mapping:
//   k_n = 16/15 √R* E* (15 m* V² / (16 √R* E*))^(1/5),  k_t = k_n,
//   γ_n = √(4 m* k_n / (1 + (π / ln e)²)),  γ_t = γ_n (or 0 without tangential damping),
//   F_n = k_n δ − γ_n v_n (no force limiting, LIGGGHTS' default). Walls: R* = R_i, m* = m_i.
// The operations are in LIGGGHTS' order so both round alike.
#include <cmath>
#include <numbers>

#include "sim/dem/contact_law.hpp"

namespace gd::sim {

struct NormalHooke {
  struct Coefficients {
    double e_star = 0, v = 0;
    double damping_denominator = 0;  // 1 + (π / ln e)²; infinite for e = 1 (no damping)
    bool tangential_damping = true;
  };
  static Coefficients coefficients(const PairCoefficients& p, const LawParameters& q) {
    Coefficients c;
    c.e_star = p.e_star;
    c.v = q.characteristic_velocity;
    const double l = std::log(p.restitution);
    c.damping_denominator = 1.0 + (std::numbers::pi / l) * (std::numbers::pi / l);
    c.tangential_damping = q.tangential_damping;
    return c;
  }
  static double stiffness(const Coefficients& c, double r_star, double m_star) {
    const double sr = std::sqrt(r_star);
    return 16.0 / 15.0 * sr * c.e_star *
           std::pow(15.0 * m_star * c.v * c.v / (16.0 * sr * c.e_star), 0.2);
  }
  static NormalTerms terms(const Coefficients& c, double delta, double r_star, double m_star,
                           double vn) {
    const double kn = stiffness(c, r_star, m_star);
    const double gn = std::sqrt(4.0 * m_star * kn / c.damping_denominator);
    return {-gn * vn + kn * delta, kn, c.tangential_damping ? gn : 0.0};
  }
  static double elastic_energy(const Coefficients& c, double delta, double r_star, double m_star) {
    return 0.5 * stiffness(c, r_star, m_star) * delta * delta;
  }
};

}  // namespace gd::sim
