#include "piv/derived_fields.hpp"

#include <cmath>

namespace gd::piv {

const char* gradient_units(const VectorField& f) {
  return f.calibration.has_fps() ? "1/s" : "1/frame";
}

DerivedFields derive_fields(const VectorField& f) {
  const std::size_t n = f.size();
  DerivedFields d;
  d.per_second = f.calibration.has_fps();
  d.vorticity.assign(n, VectorField::kNaN);
  d.divergence.assign(n, VectorField::kNaN);
  d.shear_strain.assign(n, VectorField::kNaN);
  d.speed.assign(n, VectorField::kNaN);
  d.speed_mm_s.assign(n, VectorField::kNaN);
  const bool calibrated = f.calibration.has_scale() && f.calibration.has_fps();
  for (std::size_t k = 0; k < n; ++k) {
    if (!has_value(f.flag[k])) continue;
    d.speed[k] = std::hypot(f.u[k], f.v[k]);
    if (calibrated) {
      const cv::Point2d w = f.calibration.velocity_mm_s({f.u[k], f.v[k]});
      d.speed_mm_s[k] = std::hypot(w.x, w.y);
    }
  }
  // The mm scale cancels in a velocity gradient; what remains is the frame rate and the sign
  // of the y axis.
  const double per_time = d.per_second ? f.calibration.fps : 1.0;
  const double y_sign = f.calibration.y_up ? -1.0 : 1.0;
  const auto ok = [&](int i, int j) { return has_value(f.flag[f.index(i, j)]); };
  for (int j = 1; j + 1 < f.ny(); ++j)
    for (int i = 1; i + 1 < f.nx(); ++i) {
      if (!ok(i, j) || !ok(i - 1, j) || !ok(i + 1, j) || !ok(i, j - 1) || !ok(i, j + 1)) continue;
      const std::size_t l = f.index(i - 1, j), r = f.index(i + 1, j);
      const std::size_t a = f.index(i, j - 1), b = f.index(i, j + 1);
      const double dx = f.x[i + 1] - f.x[i - 1], dy = f.y[j + 1] - f.y[j - 1];
      const double ux = (f.u[r] - f.u[l]) / dx, vx = (f.v[r] - f.v[l]) / dx;
      const double uy = (f.u[b] - f.u[a]) / dy, vy = (f.v[b] - f.v[a]) / dy;
      const std::size_t k = f.index(i, j);
      d.vorticity[k] = y_sign * per_time * (vx - uy);
      d.divergence[k] = per_time * (ux + vy);
      d.shear_strain[k] = y_sign * per_time * (uy + vx);
    }
  return d;
}

}  // namespace gd::piv
