#include "piv/field_average.hpp"

#include <cmath>

#include "core/error.hpp"

namespace gd::piv {

VectorField average_fields(std::span<const VectorField> fields) {
  if (fields.empty()) throw Error("--average", "no fields to average");
  const VectorField& f0 = fields.front();
  for (const auto& f : fields)
    if (f.x != f0.x || f.y != f0.y) throw Error("--average", "fields on different grids");
  VectorField out(f0.x, f0.y);
  out.calibration = f0.calibration;
  out.frame_a = f0.frame_a;
  out.frame_b = fields.back().frame_b;
  out.frame_separation = f0.frame_separation;
  out.averaged = 0;
  for (const auto& f : fields) out.averaged += f.averaged;
  for (std::size_t k = 0; k < out.size(); ++k) {
    for (VectorFlag want : {VectorFlag::Valid, VectorFlag::Replaced}) {
      double su = 0, sv = 0, ss = 0, sp = 0, qu = 0, qv = 0;
      int n = 0, ns = 0, np = 0;
      for (const auto& f : fields) {
        if (f.flag[k] != want) continue;
        su += f.u[k];
        sv += f.v[k];
        if (std::isfinite(f.snr[k])) ss += f.snr[k], ++ns;
        if (std::isfinite(f.peak[k])) sp += f.peak[k], ++np;
        // Independent pairs: the mean's σ is sqrt(Σσ²)/n (NaN if any is unknown).
        qu += f.u_sigma[k] * f.u_sigma[k];
        qv += f.v_sigma[k] * f.v_sigma[k];
        ++n;
      }
      if (!n) continue;
      out.u[k] = su / n;
      out.v[k] = sv / n;
      out.snr[k] = ns ? ss / ns : VectorField::kNaN;
      out.peak[k] = np ? sp / np : VectorField::kNaN;
      out.u_sigma[k] = std::sqrt(qu) / n;
      out.v_sigma[k] = std::sqrt(qv) / n;
      out.flag[k] = want;
      break;
    }
    if (has_value(out.flag[k])) continue;
    bool all_masked = true;
    for (const auto& f : fields) all_masked = all_masked && f.flag[k] == VectorFlag::Masked;
    out.flag[k] = all_masked ? VectorFlag::Masked : VectorFlag::Failed;
  }
  return out;
}

}  // namespace gd::piv
