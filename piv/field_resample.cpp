#include "piv/field_resample.hpp"

#include <algorithm>
#include <cmath>

namespace gd::piv {

GridSampler::GridSampler(const WindowGrid& g, const std::vector<double>& u,
                         const std::vector<double>& v)
    : g_(g), u_(u), v_(v) {}

GridSampler::Axis GridSampler::axis(double p, double c0, int n) const {
  if (n <= 1) return {0, 0.0};
  const double f = std::clamp((p - c0) / g_.step, 0.0, static_cast<double>(n - 1));
  const int i0 = std::min(static_cast<int>(f), n - 2);
  return {i0, f - i0};
}

cv::Point2d GridSampler::at(double x, double y) const {
  const Axis ax = axis(x, g_.cx(0), g_.nx), ay = axis(y, g_.cy(0), g_.ny);
  double su = 0, sv = 0, sw = 0;
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const int i = std::min(ax.i0 + a, g_.nx - 1), j = std::min(ay.i0 + b, g_.ny - 1);
      const double w = (a ? ax.w : 1.0 - ax.w) * (b ? ay.w : 1.0 - ay.w);
      const std::size_t k = static_cast<std::size_t>(j) * g_.nx + i;
      if (w == 0.0 || std::isnan(u_[k]) || std::isnan(v_[k])) continue;
      su += w * u_[k];
      sv += w * v_[k];
      sw += w;
    }
  if (sw <= 0.0) return {std::nan(""), std::nan("")};
  return {su / sw, sv / sw};
}

void GridSampler::dense(cv::Size size, cv::Mat& dx, cv::Mat& dy) const {
  dx.create(size, CV_32F);
  dy.create(size, CV_32F);
  std::vector<Axis> cols(size.width);
  for (int x = 0; x < size.width; ++x) cols[x] = axis(x, g_.cx(0), g_.nx);
  for (int y = 0; y < size.height; ++y) {
    const Axis ay = axis(y, g_.cy(0), g_.ny);
    const int j0 = ay.i0, j1 = std::min(ay.i0 + 1, g_.ny - 1);
    float* px = dx.ptr<float>(y);
    float* py = dy.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const Axis& ax = cols[x];
      const int i0 = ax.i0, i1 = std::min(ax.i0 + 1, g_.nx - 1);
      const std::size_t k00 = static_cast<std::size_t>(j0) * g_.nx + i0;
      const std::size_t k01 = static_cast<std::size_t>(j0) * g_.nx + i1;
      const std::size_t k10 = static_cast<std::size_t>(j1) * g_.nx + i0;
      const std::size_t k11 = static_cast<std::size_t>(j1) * g_.nx + i1;
      const double w00 = (1 - ax.w) * (1 - ay.w), w01 = ax.w * (1 - ay.w);
      const double w10 = (1 - ax.w) * ay.w, w11 = ax.w * ay.w;
      px[x] = static_cast<float>(w00 * u_[k00] + w01 * u_[k01] + w10 * u_[k10] + w11 * u_[k11]);
      py[x] = static_cast<float>(w00 * v_[k00] + w01 * v_[k01] + w10 * v_[k10] + w11 * v_[k11]);
    }
  }
}

}  // namespace gd::piv
