#include "piv/correlation_peak.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gd::piv {

namespace {

double gaussian(double l, double c, double r) {
  const double ll = std::log(l), lc = std::log(c), lr = std::log(r);
  const double den = 2.0 * ll - 4.0 * lc + 2.0 * lr;
  return den != 0.0 ? (ll - lr) / den : 0.0;
}

double parabolic(double l, double c, double r) {
  const double den = 2.0 * l - 4.0 * c + 2.0 * r;
  return den != 0.0 ? (l - r) / den : 0.0;
}

double centroid(double l, double c, double r) {
  const double den = l + c + r;
  return den != 0.0 ? (r - l) / den : 0.0;
}

double finite_clamped(double d) {
  return std::isfinite(d) ? std::clamp(d, -1.0, 1.0) : 0.0;
}

}  // namespace

double subpixel_offset(double l, double c, double r, SubpixelMethod m) {
  switch (m) {
    case SubpixelMethod::Gaussian:
      return finite_clamped(l > 0 && c > 0 && r > 0 ? gaussian(l, c, r) : centroid(l, c, r));
    case SubpixelMethod::Parabolic:
      return finite_clamped(parabolic(l, c, r));
    case SubpixelMethod::Centroid:
      return finite_clamped(centroid(l, c, r));
    case SubpixelMethod::None:
      return 0.0;
  }
  return 0.0;
}

CorrelationPeak find_peak(const FftCorrelator& c, const FftCorrelator::Workspace& ws,
                          const PeakOptions& opt) {
  CorrelationPeak pk;
  const int p = c.padded();
  const int lo = c.peak_lag_min(), hi = c.peak_lag_max();
  // Scan order (rows of lag sy, then sx, from the most negative) makes ties resolve to the
  // first maximum met, which is deterministic; MATPIV averages tied positions instead.
  float best = -std::numeric_limits<float>::infinity();
  for (int sy = lo; sy <= hi; ++sy) {
    const float* row = c.row(ws, sy);
    for (int sx = lo; sx <= hi; ++sx) {
      const float v = row[sx < 0 ? sx + p : sx];
      if (v > best) {
        best = v;
        pk.ix = sx;
        pk.iy = sy;
      }
    }
  }
  if (!std::isfinite(best)) return pk;
  pk.found = true;
  pk.height = best;

  double cc = best;
  double xl = c.value(ws, pk.ix - 1, pk.iy), xr = c.value(ws, pk.ix + 1, pk.iy);
  double yl = c.value(ws, pk.ix, pk.iy - 1), yr = c.value(ws, pk.ix, pk.iy + 1);
  if (opt.overlap_weight_correction && c.mode() == CorrelationMode::Linear) {
    const double n = c.window();
    auto w = [n](int sx, int sy) { return (1.0 - std::abs(sx) / n) * (1.0 - std::abs(sy) / n); };
    cc /= w(pk.ix, pk.iy);
    xl /= w(pk.ix - 1, pk.iy);
    xr /= w(pk.ix + 1, pk.iy);
    yl /= w(pk.ix, pk.iy - 1);
    yr /= w(pk.ix, pk.iy + 1);
  }
  SubpixelMethod m = opt.subpixel;
  // MATPIV's intpeak: any non-positive value among the five makes both axes use the centroid.
  if (m == SubpixelMethod::Gaussian && !(cc > 0 && xl > 0 && xr > 0 && yl > 0 && yr > 0))
    m = SubpixelMethod::Centroid;
  pk.dx = pk.ix + subpixel_offset(xl, cc, xr, m);
  pk.dy = pk.iy + subpixel_offset(yl, cc, yr, m);

  if (opt.want_snr) {
    const int slo = c.snr_lag_min(), shi = c.snr_lag_max();
    float second = -std::numeric_limits<float>::infinity();
    for (int sy = slo; sy <= shi; ++sy) {
      const float* row = c.row(ws, sy);
      const bool near_row = std::abs(sy - pk.iy) <= 3;
      for (int sx = slo; sx <= shi; ++sx) {
        if (near_row && std::abs(sx - pk.ix) <= 3) continue;
        second = std::max(second, row[sx < 0 ? sx + p : sx]);
      }
    }
    pk.snr = second > 0 ? best / second : std::numeric_limits<double>::infinity();
  }
  return pk;
}

}  // namespace gd::piv
