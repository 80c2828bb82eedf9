#include "piv/image_deform.hpp"

#include <cmath>
#include <span>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace gd::piv {

namespace {

// Whole-sample mirror of an index into [0, n): -1 -> 1, n -> n − 2.
inline int mirror(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

// In-place B-spline prefilter of one line for the given poles (Unser 1999): the gain, then a
// causal and an anticausal recursion per pole, mirror boundary.
void prefilter_line(double* c, int n, std::span<const double> poles) {
  if (n < 2) return;
  double lambda = 1.0;
  for (double z : poles) lambda *= (1.0 - z) * (1.0 - 1.0 / z);
  for (int k = 0; k < n; ++k) c[k] *= lambda;
  for (double z : poles) {
    // Causal initialisation, truncated where |z|^k drops below 1e-10.
    const int horizon =
        std::min(n, static_cast<int>(std::ceil(std::log(1e-10) / std::log(std::abs(z)))));
    double zk = z, sum = c[0];
    for (int k = 1; k < horizon; ++k) {
      sum += zk * c[k];
      zk *= z;
    }
    c[0] = sum;
    for (int k = 1; k < n; ++k) c[k] += z * c[k - 1];
    c[n - 1] = (z / (z * z - 1.0)) * (c[n - 1] + z * c[n - 2]);
    for (int k = n - 2; k >= 0; --k) c[k] = z * (c[k + 1] - c[k]);
  }
}

constexpr double kCubicPoles[] = {-0.26794919243112270};  // √3 − 2
constexpr double kQuinticPoles[] = {-0.43057534709997379, -0.04309628820326465};

// Quintic B-spline weights for taps floor(x) − 2 .. floor(x) + 3 at t = x − floor(x).
inline void bspline5_weights(double t, double w[6]) {
  const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t, s = 1.0 - t;
  const double s2 = s * s;
  w[0] = s2 * s2 * s / 120.0;
  w[1] = (5 * t5 - 20 * t4 + 20 * t3 + 20 * t2 - 50 * t + 26) / 120.0;
  w[2] = (-10 * t5 + 30 * t4 - 60 * t2 + 66) / 120.0;
  w[3] = (10 * t5 - 20 * t4 - 20 * t3 + 20 * t2 + 50 * t + 26) / 120.0;
  w[4] = (-5 * t5 + 5 * t4 + 10 * t3 + 10 * t2 + 5 * t + 1) / 120.0;
  w[5] = t5 / 120.0;
}

}  // namespace

void bspline_prefilter(double* c, int n) {
  prefilter_line(c, n, kCubicPoles);
}

void bspline_weights(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
  w[0] = s * s * s / 6.0;
  w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  w[3] = t3 / 6.0;
}

cv::Mat bspline_coefficients(const cv::Mat& img, int threads, ImageInterpolation interp) {
  const std::span<const double> poles = interp == ImageInterpolation::BSpline5
                                            ? std::span<const double>(kQuinticPoles)
                                            : std::span<const double>(kCubicPoles);
  cv::Mat c64, t64;
  img.convertTo(c64, CV_64F);
  // Rows, then the columns as rows of the transpose (cache-friendly).
  auto rows = [&](cv::Mat& m) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int y = 0; y < m.rows; ++y) prefilter_line(m.ptr<double>(y), m.cols, poles);
  };
  rows(c64);
  cv::transpose(c64, t64);
  rows(t64);
  cv::transpose(t64, c64);
  cv::Mat out;
  c64.convertTo(out, CV_32F);
  return out;
}

cv::Mat deform_half(const cv::Mat& src, const cv::Mat& dx, const cv::Mat& dy, double sign,
                    ImageInterpolation interp, int threads) {
  const int w = src.cols, h = src.rows;
  const float k = static_cast<float>(0.5 * sign);
  cv::Mat out(src.size(), CV_32F);
  if (interp == ImageInterpolation::Bilinear) {
    cv::Mat mx(src.size(), CV_32F), my(src.size(), CV_32F);
    for (int y = 0; y < h; ++y) {
      const float *px = dx.ptr<float>(y), *py = dy.ptr<float>(y);
      float *ox = mx.ptr<float>(y), *oy = my.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        ox[x] = static_cast<float>(x) + k * px[x];
        oy[x] = static_cast<float>(y) + k * py[x];
      }
    }
    cv::remap(src, out, mx, my, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    return out;
  }
  if (interp == ImageInterpolation::BSpline5) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int y = 0; y < h; ++y) {
      const float *px = dx.ptr<float>(y), *py = dy.ptr<float>(y);
      float* o = out.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const double sx = x + k * px[x], sy = y + k * py[x];
        const double fx = std::floor(sx), fy = std::floor(sy);
        double wx[6], wy[6];
        bspline5_weights(sx - fx, wx);
        bspline5_weights(sy - fy, wy);
        const int ix = static_cast<int>(fx) - 2, iy = static_cast<int>(fy) - 2;
        int cols[6];
        for (int a = 0; a < 6; ++a) cols[a] = mirror(ix + a, w);
        double acc = 0.0;
        for (int b = 0; b < 6; ++b) {
          const float* row = src.ptr<float>(mirror(iy + b, h));
          double r = 0.0;
          for (int a = 0; a < 6; ++a) r += wx[a] * row[cols[a]];
          acc += wy[b] * r;
        }
        o[x] = static_cast<float>(acc);
      }
    }
    return out;
  }
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int y = 0; y < h; ++y) {
    const float *px = dx.ptr<float>(y), *py = dy.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const double sx = x + k * px[x], sy = y + k * py[x];
      const double fx = std::floor(sx), fy = std::floor(sy);
      double wx[4], wy[4];
      bspline_weights(sx - fx, wx);
      bspline_weights(sy - fy, wy);
      const int ix = static_cast<int>(fx) - 1, iy = static_cast<int>(fy) - 1;
      int cols[4];
      for (int a = 0; a < 4; ++a) cols[a] = mirror(ix + a, w);
      double acc = 0.0;
      for (int b = 0; b < 4; ++b) {
        const float* row = src.ptr<float>(mirror(iy + b, h));
        acc += wy[b] * (wx[0] * row[cols[0]] + wx[1] * row[cols[1]] + wx[2] * row[cols[2]] +
                        wx[3] * row[cols[3]]);
      }
      o[x] = static_cast<float>(acc);
    }
  }
  return out;
}

}  // namespace gd::piv
