#pragma once
// LIGGGHTS' tangential model `no_history` (tangential_model_no_history.h): viscous friction
// without a spring, so nothing is kept per contact:
//   F_t = −min(μ|F_n|, γ_t |v_t|) v_t / |v_t|   (0 when v_t = 0).
// A contact that sticks under a static load still creeps (no spring holds it): the law suits
// collisional flows, not heaps.
#include <algorithm>
#include <cmath>

#include "sim/dem/contact_law.hpp"
#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct TangentialNoHistory {
  static constexpr std::size_t kHistorySlots = 0;
  static Vec3 force(const NormalTerms& t, double mu, double, Vec3, Vec3 v, double&, double&,
                    double&) {
    const double vrel = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    const double f = std::min(mu * std::abs(t.fn), t.gt * vrel);
    // Selected, not branched, as in tangential_history.hpp.
    const double scale = vrel != 0.0 ? f / vrel : 0.0;
    return {-scale * v.x, -scale * v.y, -scale * v.z};
  }
  static double elastic_energy(double, Vec3) { return 0; }
};

}  // namespace gd::sim
