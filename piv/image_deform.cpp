#include "piv/image_deform.hpp"

#include <cmath>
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

// In-place cubic B-spline prefilter of one line (stride `step` elements).
void prefilter_line(double* c, int n) {
  if (n < 2) return;
  const double z = std::sqrt(3.0) - 2.0, lambda = (1.0 - z) * (1.0 - 1.0 / z);
  for (int k = 0; k < n; ++k) c[k] *= lambda;
  // Causal initialisation, mirror boundary, truncated where z^k drops below 1e-10.
  const int horizon = std::min(n, static_cast<int>(std::ceil(std::log(1e-10) / std::log(-z))));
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

inline void bspline_weights(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
  w[0] = s * s * s / 6.0;
  w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  w[3] = t3 / 6.0;
}

}  // namespace

cv::Mat bspline_coefficients(const cv::Mat& img, int threads) {
  const int w = img.cols, h = img.rows;
  cv::Mat c64;
  img.convertTo(c64, CV_64F);
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> line(h);
#pragma omp for schedule(static)
    for (int y = 0; y < h; ++y) prefilter_line(c64.ptr<double>(y), w);
#pragma omp for schedule(static)
    for (int x = 0; x < w; ++x) {
      for (int y = 0; y < h; ++y) line[y] = c64.at<double>(y, x);
      prefilter_line(line.data(), h);
      for (int y = 0; y < h; ++y) c64.at<double>(y, x) = line[y];
    }
  }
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
