#pragma once
// LIGGGHTS' normal model `hertz` (normal_model_hertz.h), with a = √(R*δ):
//   k_n = 4/3 E* a, F_n = k_n δ − γ_n v_n, γ_n = −2√(5/6) β √(S_n m*), S_n = 2E* a,
//   and for the tangential model k_t = S_t = 8G* a, γ_t = −2√(5/6) β √(S_t m*),
//   β = ln e / √(ln² e + π²) (materials.hpp); no force limiting, as LIGGGHTS' default.
#include <cmath>

#include "sim/dem/contact_law.hpp"

namespace gd::sim {

struct NormalHertz {
  // k_n = kn_c a, k_t = kt_c a, γ_n = gn_c √(a m*), γ_t = gt_c √(a m*)
  struct Coefficients {
    double kn_c = 0, kt_c = 0, gn_c = 0, gt_c = 0, e_star = 0;
  };
  static Coefficients coefficients(const PairCoefficients& p, const LawParameters&) {
    Coefficients c;
    c.e_star = p.e_star;
    c.kn_c = 4.0 / 3.0 * p.e_star;
    c.kt_c = 8.0 * p.g_star;
    // β ≤ 0 so γ ≥ 0.
    const double bf = -2.0 * std::sqrt(5.0 / 6.0) * p.beta;
    c.gn_c = bf * std::sqrt(2.0 * p.e_star);
    c.gt_c = bf * std::sqrt(8.0 * p.g_star);
    return c;
  }
  static NormalTerms terms(const Coefficients& c, double delta, double r_star, double m_star,
                           double vn) {
    const double a = std::sqrt(r_star * delta);
    const double sam = std::sqrt(a * m_star);
    return {c.kn_c * a * delta - c.gn_c * sam * vn, c.kt_c * a, c.gt_c * sam};
  }
  // (8/15) E* √R* δ^(5/2), the work of k_n δ from 0 to δ.
  static double elastic_energy(const Coefficients& c, double delta, double r_star, double) {
    return 8.0 / 15.0 * c.e_star * std::sqrt(r_star) * std::pow(delta, 2.5);
  }
};

}  // namespace gd::sim
