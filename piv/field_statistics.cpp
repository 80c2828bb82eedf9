#include "piv/field_statistics.hpp"

#include <cmath>

#include "core/error.hpp"

namespace gd::piv {

void FieldStatistics::add(const VectorField& f) {
  if (fields_ == 0) {
    first_ = VectorField(f.x, f.y);
    first_.calibration = f.calibration;
    first_.frame_a = f.frame_a;
    first_.frame_separation = f.frame_separation;
    cells_.assign(f.size(), Cell{});
  } else if (f.x != first_.x || f.y != first_.y) {
    throw Error("--average all", "fields on different grids");
  }
  for (std::size_t k = 0; k < f.size(); ++k) {
    Cell& c = cells_[k];
    if (f.flag[k] == VectorFlag::Masked) ++c.n_masked;
    if (!has_value(f.flag[k])) continue;
    if (f.flag[k] == VectorFlag::Valid) ++c.n_valid;
    // Welford: the running mean and the sum of squared deviations, stable for long series.
    ++c.n;
    const double du = f.u[k] - c.mu, dv = f.v[k] - c.mv;
    c.mu += du / c.n;
    c.mv += dv / c.n;
    c.qu += du * (f.u[k] - c.mu);
    c.qv += dv * (f.v[k] - c.mv);
    if (std::isfinite(f.snr[k])) c.snr += f.snr[k], ++c.n_snr;
    if (std::isfinite(f.peak[k])) c.peak += f.peak[k], ++c.n_peak;
    c.su2 += f.u_sigma[k] * f.u_sigma[k];
    c.sv2 += f.v_sigma[k] * f.v_sigma[k];
  }
  last_frame_b_ = f.frame_b;
  averaged_ += f.averaged;
  ++fields_;
}

FieldMoments FieldStatistics::result() const {
  if (fields_ == 0) throw Error("--average all", "no fields to average");
  FieldMoments m;
  m.mean = first_;
  m.mean.frame_b = last_frame_b_;
  m.mean.averaged = averaged_;
  const std::size_t n = cells_.size();
  m.u_rms.assign(n, VectorField::kNaN);
  m.v_rms.assign(n, VectorField::kNaN);
  m.samples.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const Cell& c = cells_[k];
    m.samples[k] = c.n;
    if (c.n == 0) {
      m.mean.flag[k] = c.n_masked == fields_ ? VectorFlag::Masked : VectorFlag::Failed;
      continue;
    }
    m.mean.flag[k] = c.n_valid > 0 ? VectorFlag::Valid : VectorFlag::Replaced;
    m.mean.u[k] = c.mu;
    m.mean.v[k] = c.mv;
    m.u_rms[k] = std::sqrt(c.qu / c.n);
    m.v_rms[k] = std::sqrt(c.qv / c.n);
    m.mean.snr[k] = c.n_snr ? c.snr / c.n_snr : VectorField::kNaN;
    m.mean.peak[k] = c.n_peak ? c.peak / c.n_peak : VectorField::kNaN;
    m.mean.u_sigma[k] = std::sqrt(c.su2) / c.n;
    m.mean.v_sigma[k] = std::sqrt(c.sv2) / c.n;
  }
  return m;
}

}  // namespace gd::piv
