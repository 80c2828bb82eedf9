#include "piv/image_deform.hpp"

#include <algorithm>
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

// The prefilter down every column of a row-major image, run across the rows so that each step
// reads and writes whole row segments (no transposes): per column the operations and their order
// are prefilter_line's, so the result is bit-identical to filtering the transpose's rows, and the
// columns split among threads (the transposes were serial: on 2 threads the quintic pass's
// prefilter was a fifth of Demo3's wall time).
void prefilter_columns(cv::Mat& c, std::span<const double> poles, int threads) {
  const int n = c.rows, w = c.cols;
  if (n < 2) return;
  double lambda = 1.0;
  for (double z : poles) lambda *= (1.0 - z) * (1.0 - 1.0 / z);
  const int parts = std::max(1, std::min(threads, w / 64));
#pragma omp parallel for num_threads(parts) schedule(static)
  for (int part = 0; part < parts; ++part) {
    const int x0 = w * part / parts, m = w * (part + 1) / parts - x0;
    auto row = [&](int y) { return c.ptr<double>(y) + x0; };
    for (int y = 0; y < n; ++y) {
      double* r = row(y);
      for (int x = 0; x < m; ++x) r[x] *= lambda;
    }
    std::vector<double> sum(static_cast<std::size_t>(m));
    for (double z : poles) {
      const int horizon =
          std::min(n, static_cast<int>(std::ceil(std::log(1e-10) / std::log(std::abs(z)))));
      std::copy(row(0), row(0) + m, sum.begin());
      double zk = z;
      for (int k = 1; k < horizon; ++k) {
        const double* r = row(k);
        for (int x = 0; x < m; ++x) sum[static_cast<std::size_t>(x)] += zk * r[x];
        zk *= z;
      }
      std::copy(sum.begin(), sum.end(), row(0));
      for (int k = 1; k < n; ++k) {
        double* r = row(k);
        const double* p = row(k - 1);
        for (int x = 0; x < m; ++x) r[x] += z * p[x];
      }
      {
        double* r = row(n - 1);
        const double* p = row(n - 2);
        for (int x = 0; x < m; ++x) r[x] = (z / (z * z - 1.0)) * (r[x] + z * p[x]);
      }
      for (int k = n - 2; k >= 0; --k) {
        double* r = row(k);
        const double* q = row(k + 1);
        for (int x = 0; x < m; ++x) r[x] = z * (q[x] - r[x]);
      }
    }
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
  // Rows (converted to double on the way), then columns, then back to float: every step split
  // among the threads.
  cv::Mat c64(img.size(), CV_64F), src;
  if (img.depth() == CV_32F)
    src = img;
  else
    img.convertTo(src, CV_32F);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int y = 0; y < c64.rows; ++y) {
    const float* in = src.ptr<float>(y);
    double* r = c64.ptr<double>(y);
    for (int x = 0; x < c64.cols; ++x) r[x] = in[x];
    prefilter_line(r, c64.cols, poles);
  }
  prefilter_columns(c64, poles, threads);
  cv::Mat out(img.size(), CV_32F);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int y = 0; y < c64.rows; ++y) {
    const double* r = c64.ptr<double>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < c64.cols; ++x) o[x] = static_cast<float>(r[x]);
  }
  return out;
}

cv::Mat deform_half(const cv::Mat& src, const cv::Mat& dx, const cv::Mat& dy, double sign,
                    ImageInterpolation interp, int threads) {
  const int w = src.cols, h = src.rows;
  const float k = static_cast<float>(0.5 * sign);
  cv::Mat out(src.size(), CV_32F);
  if (interp == ImageInterpolation::Bilinear) {
    cv::Mat mx(src.size(), CV_32F), my(src.size(), CV_32F);
#pragma omp parallel for num_threads(threads) schedule(static)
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
        double acc = 0.0;
        if (ix >= 0 && ix + 5 < w && iy >= 0 && iy + 5 < h) {
          // Inside the image (nearly every pixel): no mirroring, the same sums.
          for (int b = 0; b < 6; ++b) {
            const float* row = src.ptr<float>(iy + b) + ix;
            double r = 0.0;
            for (int a = 0; a < 6; ++a) r += wx[a] * row[a];
            acc += wy[b] * r;
          }
        } else {
          int cols[6];
          for (int a = 0; a < 6; ++a) cols[a] = mirror(ix + a, w);
          for (int b = 0; b < 6; ++b) {
            const float* row = src.ptr<float>(mirror(iy + b, h));
            double r = 0.0;
            for (int a = 0; a < 6; ++a) r += wx[a] * row[cols[a]];
            acc += wy[b] * r;
          }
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
