#pragma once
// LIGGGHTS' tangential model `history` (tangential_model_history.h): the Mindlin spring with
// history ξ, three doubles per contact, stored once per pair (contact_history.hpp):
//   ξ += v_t dt, ξ −= (ξ·n)n, F_t = −k_t ξ; Coulomb cap μ|F_n| on the spring part, with
//   ξ = −F_t/k_t while sliding (no damping then), else F_t −= γ_t v_t.
#include <cmath>

#include "sim/dem/contact_law.hpp"
#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct TangentialHistory {
  static constexpr std::size_t kHistorySlots = 3;
  // `v` is the slip velocity at the contact point; hx, hy, hz hold ξ and are updated.
  static Vec3 force(const NormalTerms& t, double mu, double dt, Vec3 n, Vec3 v, double& hx,
                    double& hy, double& hz) {
    double sx = hx + v.x * dt, sy = hy + v.y * dt, sz = hz + v.z * dt;
    const double sn = sx * n.x + sy * n.y + sz * n.z;
    sx -= sn * n.x;
    sy -= sn * n.y;
    sz -= sn * n.z;
    const double kt = t.kt;
    double ftx = -kt * sx, fty = -kt * sy, ftz = -kt * sz;
    // Both outcomes computed, then selected, so a batch of contacts vectorizes (the ratio is
    // only used where s2 > 0).
    const double f_fric = mu * std::abs(t.fn);
    const double s2 = sx * sx + sy * sy + sz * sz;
    const bool slide = kt * kt * s2 > f_fric * f_fric;
    const double ratio = f_fric / (kt * std::sqrt(s2));
    const double fsx = ftx * ratio, fsy = fty * ratio, fsz = ftz * ratio;
    ftx = slide ? fsx : ftx - t.gt * v.x;
    fty = slide ? fsy : fty - t.gt * v.y;
    ftz = slide ? fsz : ftz - t.gt * v.z;
    hx = slide ? -fsx / kt : sx;
    hy = slide ? -fsy / kt : sy;
    hz = slide ? -fsz / kt : sz;
    return {ftx, fty, ftz};
  }
  static double elastic_energy(double kt, Vec3 xi) { return 0.5 * kt * norm2(xi); }
};

}  // namespace gd::sim
