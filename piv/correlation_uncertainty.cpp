#include "piv/correlation_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gd::piv {

namespace {

constexpr int kReach = 0;

struct AxisSums {
  double c_minus = 0, c_plus = 0;
  double var_sum = 0;  // σ² of Σ (c+ − c−)
};

double axis_sigma(const AxisSums& s, double c0) {
  const double cm = s.c_minus, cp = s.c_plus, var_sum = s.var_sum;
  if (!(c0 > 0 && cm > 0 && cp > 0)) return std::nan("");
  const double den = 2.0 * std::log(cm) - 4.0 * std::log(c0) + 2.0 * std::log(cp);
  if (!(den < 0)) return std::nan("");
  // d/dΔ of the Gaussian estimator (ln C− − ln C+) / den when C± move by ±Δ/2.
  return std::sqrt(var_sum) * 0.5 * (1.0 / cp + 1.0 / cm) / -den;
}

double window_mean(const cv::Mat& m, int x, int y, int n) {
  double s = 0;
  for (int j = 0; j < n; ++j) {
    const float* r = m.ptr<float>(y + j) + x;
    for (int i = 0; i < n; ++i) s += r[i];
  }
  return s / (static_cast<double>(n) * n);
}

}  // namespace

cv::Point2d correlation_uncertainty(const cv::Mat& a, const cv::Mat& b, int xa, int ya, int xb,
                                    int yb, int n, int sx, int sy) {
  const double ma = window_mean(a, xa, ya, n), mb = window_mean(b, xb, yb, n);
  // A and B (mean subtracted) with a one-pixel zero border, so A's lags ±1 and B's lags s ± 1
  // near the window need no bounds tests; the zero padding is that of the linear correlation.
  const int m = n + 2;
  std::vector<double> aa(static_cast<std::size_t>(m) * m, 0.0), bb(aa.size(), 0.0);
  for (int j = 0; j < n; ++j) {
    const float* ra = a.ptr<float>(ya + j) + xa;
    const float* rb = b.ptr<float>(yb + j) + xb;
    for (int i = 0; i < n; ++i) {
      aa[static_cast<std::size_t>(j + 1) * m + i + 1] = ra[i] - ma;
      bb[static_cast<std::size_t>(j + 1) * m + i + 1] = rb[i] - mb;
    }
  }
  auto bv = [&](int i, int j) {  // B' at window coordinates (i, j), 0 outside
    if (i < -1 || j < -1 || i > n || j > n) return 0.0;
    return bb[static_cast<std::size_t>(j + 1) * m + i + 1];
  };
  auto av = [&](int i, int j) {  // A' at (i, j) in [-1, n]², 0 outside the window
    return aa[static_cast<std::size_t>(j + 1) * m + i + 1];
  };
  // Per pixel, Wieneke's contribution A(i) B(i+1) − A(i+1) B(i): summed it is C(+1) − C(−1),
  // and it vanishes pixel by pixel when B matches A, so its spread is what the mismatch
  // (noise, particles entering or leaving, unresolved flow) adds.
  double c0 = 0;
  AxisSums x, y;
  const int m1 = n + 1;
  // With kReach = 0 the variance of the sum is Σ (d − d̄)², kept as Σd and Σd² (no buffers).
  std::vector<double> dx, dy;
  if constexpr (kReach > 0) {
    dx.resize(static_cast<std::size_t>(m1) * m1);
    dy.resize(dx.size());
  }
  double sx1 = 0, sx2 = 0, sy1 = 0, sy2 = 0;
  for (int j = -1; j < n; ++j)
    for (int i = -1; i < n; ++i) {
      const int bi = i + sx, bj = j + sy;
      const double a00 = av(i, j), b00 = bv(bi, bj);
      c0 += a00 * b00;
      const double xp = a00 * bv(bi + 1, bj), xm = av(i + 1, j) * b00;
      const double yp = a00 * bv(bi, bj + 1), ym = av(i, j + 1) * b00;
      x.c_plus += xp;
      x.c_minus += xm;
      y.c_plus += yp;
      y.c_minus += ym;
      const double ex = xp - xm, ey = yp - ym;
      if constexpr (kReach > 0) {
        dx[static_cast<std::size_t>(j + 1) * m1 + i + 1] = ex;
        dy[static_cast<std::size_t>(j + 1) * m1 + i + 1] = ey;
      } else {
        sx1 += ex;
        sx2 += ex * ex;
        sy1 += ey;
        sy2 += ey * ey;
      }
    }
  // σ² of the sum: the contributions of neighbouring pixels are correlated (a particle image
  // spans a few pixels), so the variance may take their covariance within kReach pixels, not
  // only the diagonal Σ (d − d̄)² of independent pixels.
  auto var_sum = [&](const std::vector<double>& d) {
    double mean = 0;
    for (double e : d) mean += e;
    mean /= static_cast<double>(d.size());
    double v = 0;
    for (int j = 0; j < m1; ++j)
      for (int i = 0; i < m1; ++i) {
        const double di = d[static_cast<std::size_t>(j) * m1 + i] - mean;
        for (int q = std::max(0, j - kReach); q <= std::min(m1 - 1, j + kReach); ++q)
          for (int p = std::max(0, i - kReach); p <= std::min(m1 - 1, i + kReach); ++p)
            v += di * (d[static_cast<std::size_t>(q) * m1 + p] - mean);
      }
    return std::max(0.0, v);
  };
  if constexpr (kReach > 0) {
    x.var_sum = var_sum(dx);
    y.var_sum = var_sum(dy);
  } else {
    const double cnt = static_cast<double>(m1) * m1;
    x.var_sum = std::max(0.0, sx2 - sx1 * sx1 / cnt);
    y.var_sum = std::max(0.0, sy2 - sy1 * sy1 / cnt);
  }
  return {axis_sigma(x, c0), axis_sigma(y, c0)};
}

}  // namespace gd::piv
