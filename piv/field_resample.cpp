#include "piv/field_resample.hpp"

#include <algorithm>
#include <cmath>

#include "piv/image_deform.hpp"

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

namespace {

// Pads a row-major nx x ny field by `ghost` nodes each side, continuing it linearly.
std::vector<double> pad_linear(const std::vector<double>& f, int nx, int ny, int ghost) {
  const int px = nx + 2 * ghost, py = ny + 2 * ghost;
  std::vector<double> out(static_cast<std::size_t>(px) * py);
  auto src = [&](int i, int j) { return f[static_cast<std::size_t>(j) * nx + i]; };
  // Along x for the original rows, then along y for every padded column.
  for (int j = 0; j < ny; ++j)
    for (int i = -ghost; i < nx + ghost; ++i) {
      double val;
      if (i >= 0 && i < nx)
        val = src(i, j);
      else if (nx == 1)
        val = src(0, j);
      else if (i < 0)
        val = src(0, j) + i * (src(1, j) - src(0, j));
      else
        val = src(nx - 1, j) + (i - nx + 1) * (src(nx - 1, j) - src(nx - 2, j));
      out[static_cast<std::size_t>(j + ghost) * px + (i + ghost)] = val;
    }
  auto at = [&](int i, int j) -> double& { return out[static_cast<std::size_t>(j) * px + i]; };
  for (int i = 0; i < px; ++i)
    for (int j = -ghost; j < 0; ++j) {
      const int top = ghost, bottom = ghost + ny - 1;
      at(i, j + ghost) = ny == 1 ? at(i, top) : at(i, top) + j * (at(i, top + 1) - at(i, top));
      const int jb = ny - 1 - j;  // ny .. ny + ghost − 1
      at(i, jb + ghost) = ny == 1
                              ? at(i, bottom)
                              : at(i, bottom) + (jb - ny + 1) * (at(i, bottom) - at(i, bottom - 1));
    }
  return out;
}

}  // namespace

CubicGridField::CubicGridField(const WindowGrid& g, const std::vector<double>& u,
                               const std::vector<double>& v)
    : nx_(g.nx + 2 * kGhost),
      ny_(g.ny + 2 * kGhost),
      cx0_(g.cx(0)),
      cy0_(g.cy(0)),
      step_(g.step),
      u_(pad_linear(u, g.nx, g.ny, kGhost)),
      v_(pad_linear(v, g.nx, g.ny, kGhost)) {
  // Interpolating cubic spline: B-spline coefficients of the padded nodes, rows then columns.
  std::vector<double> col(ny_);
  for (std::vector<double>* f : {&u_, &v_}) {
    for (int j = 0; j < ny_; ++j)
      bspline_prefilter(f->data() + static_cast<std::size_t>(j) * nx_, nx_);
    for (int i = 0; i < nx_; ++i) {
      for (int j = 0; j < ny_; ++j) col[j] = (*f)[static_cast<std::size_t>(j) * nx_ + i];
      bspline_prefilter(col.data(), ny_);
      for (int j = 0; j < ny_; ++j) (*f)[static_cast<std::size_t>(j) * nx_ + i] = col[j];
    }
  }
}

CubicGridField::Tap CubicGridField::tap(double p, double c0, int n) const {
  // Position in padded node units, kept where all four taps exist.
  const double f = std::clamp((p - c0) / step_ + kGhost, 1.0, n - 2.0 - 1e-9);
  const int i1 = static_cast<int>(std::floor(f));
  Tap tp{i1 - 1, {}};
  bspline_weights(f - i1, tp.w);
  return tp;
}

cv::Point2d CubicGridField::at(double x, double y) const {
  const Tap tx = tap(x, cx0_, nx_), ty = tap(y, cy0_, ny_);
  double su = 0, sv = 0;
  for (int b = 0; b < 4; ++b) {
    const std::size_t row = static_cast<std::size_t>(ty.i0 + b) * nx_;
    double ru = 0, rv = 0;
    for (int a = 0; a < 4; ++a) {
      ru += tx.w[a] * u_[row + tx.i0 + a];
      rv += tx.w[a] * v_[row + tx.i0 + a];
    }
    su += ty.w[b] * ru;
    sv += ty.w[b] * rv;
  }
  return {su, sv};
}

void CubicGridField::dense(cv::Size size, cv::Mat& dx, cv::Mat& dy, int threads) const {
  dx.create(size, CV_32F);
  dy.create(size, CV_32F);
  // Separable: every padded node row interpolated to every column, then down the columns.
  std::vector<Tap> cols(size.width);
  for (int x = 0; x < size.width; ++x) cols[x] = tap(x, cx0_, nx_);
  std::vector<double> ru(static_cast<std::size_t>(ny_) * size.width),
      rv(static_cast<std::size_t>(ny_) * size.width);
  for (int j = 0; j < ny_; ++j)
    for (int x = 0; x < size.width; ++x) {
      const Tap& t = cols[x];
      const std::size_t k = static_cast<std::size_t>(j) * nx_ + t.i0;
      double su = 0, sv = 0;
      for (int a = 0; a < 4; ++a) {
        su += t.w[a] * u_[k + a];
        sv += t.w[a] * v_[k + a];
      }
      ru[static_cast<std::size_t>(j) * size.width + x] = su;
      rv[static_cast<std::size_t>(j) * size.width + x] = sv;
    }
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int y = 0; y < size.height; ++y) {
    const Tap t = tap(y, cy0_, ny_);
    float* px = dx.ptr<float>(y);
    float* py = dy.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      double su = 0, sv = 0;
      for (int b = 0; b < 4; ++b) {
        const std::size_t k = static_cast<std::size_t>(t.i0 + b) * size.width + x;
        su += t.w[b] * ru[k];
        sv += t.w[b] * rv[k];
      }
      px[x] = static_cast<float>(su);
      py[x] = static_cast<float>(sv);
    }
  }
}

}  // namespace gd::piv
