#include "tracking/exp_fit.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

// GCC 12 reports -Wmaybe-uninitialized inside Eigen's AVX-512 matrix-vector kernels that the
// Levenberg-Marquardt solver instantiates here (a known false positive of the intrinsics).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>

namespace gd::tracking {

namespace {

// Residuals r_i = k1·e^(−k2 y_i) + a − α_i, parameters (k1, k2, a).
struct ExpModel {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  const std::vector<double>& y;
  const std::vector<double>& alpha;
  int inputs() const { return 3; }
  int values() const { return static_cast<int>(y.size()); }
  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    for (std::size_t i = 0; i < y.size(); ++i)
      r[static_cast<Eigen::Index>(i)] = p[0] * std::exp(-p[1] * y[i]) + p[2] - alpha[i];
    return 0;
  }
  int df(const Eigen::VectorXd& p, Eigen::MatrixXd& j) const {
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double e = std::exp(-p[1] * y[i]);
      const auto k = static_cast<Eigen::Index>(i);
      j(k, 0) = e;
      j(k, 1) = -p[0] * y[i] * e;
      j(k, 2) = 1.0;
    }
    return 0;
  }
};

const char* lm_status(int s) {
  switch (s) {
    case 0:
      return "improper input parameters";
    case 5:
      return "too many function evaluations";
    case 9:
      return "stopped";
    default:
      return "unknown status";
  }
}

}  // namespace

FitResult fit_splitting_angle(std::span<const double> y_in, std::span<const double> a_in,
                              const FitSettings& s) {
  FitResult out;
  std::vector<double> y, a;
  for (std::size_t i = 0; i < std::min(y_in.size(), a_in.size()); ++i) {
    if (!std::isfinite(y_in[i]) || !std::isfinite(a_in[i])) continue;
    if (s.y_min_mm && y_in[i] < *s.y_min_mm) continue;
    if (s.y_max_mm && y_in[i] > *s.y_max_mm) continue;
    y.push_back(y_in[i]);
    a.push_back(a_in[i]);
  }
  out.points = static_cast<int>(y.size());
  if (out.points < s.min_points) {
    out.status = "only " + std::to_string(out.points) + " usable points, the fit needs " +
                 std::to_string(s.min_points) + " (--fit-min-points)";
    return out;
  }
  const auto [ymin_it, ymax_it] = std::minmax_element(y.begin(), y.end());
  out.y_min_mm = *ymin_it;
  out.y_max_mm = *ymax_it;
  const double range = out.y_max_mm - out.y_min_mm;
  if (!(range > 0.0)) {
    out.status = "the points span no distance travelled";
    return out;
  }
  // Start: for fixed k2 the model is linear in (k1, a); take the k2 of the grid with the
  // smallest residual, measuring y from the range's start to keep exp() well scaled.
  const double y0 = out.y_min_mm;
  double best_sse = INFINITY, best_k2 = 1.0 / range, best_k1 = 0.0, best_a = 0.0;
  for (int g = 0; g <= 60; ++g) {
    const double k2 = 0.1 / range * std::pow(500.0, g / 60.0);
    double see = 0, se = 0, s1 = 0, sa = 0, sea = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double e = std::exp(-k2 * (y[i] - y0));
      see += e * e;
      se += e;
      s1 += 1.0;
      sa += a[i];
      sea += e * a[i];
    }
    const double det = see * s1 - se * se;
    if (std::abs(det) < 1e-12) continue;
    const double k1 = (sea * s1 - se * sa) / det, c = (see * sa - se * sea) / det;
    double sse = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double r = k1 * std::exp(-k2 * (y[i] - y0)) + c - a[i];
      sse += r * r;
    }
    if (sse < best_sse) {
      best_sse = sse;
      best_k2 = k2;
      best_k1 = k1 * std::exp(k2 * y0);
      best_a = c;
    }
  }
  ExpModel model{y, a};
  Eigen::VectorXd p(3);
  p << best_k1, best_k2, best_a;
  Eigen::LevenbergMarquardt<ExpModel> lm(model);
  lm.parameters.maxfev = s.max_iterations;
  const int status = lm.minimize(p);
  out.iterations = static_cast<int>(lm.nfev);
  if (status == 0 || status == 5 || status == 9) {
    out.status = std::string("Levenberg-Marquardt did not converge: ") + lm_status(status);
    return out;
  }
  if (!p.allFinite()) {
    out.status = "Levenberg-Marquardt diverged (non-finite parameters)";
    return out;
  }
  Eigen::VectorXd r(y.size());
  Eigen::MatrixXd j(y.size(), 3);
  model(p, r);
  model.df(p, j);
  const double sse = r.squaredNorm();
  double mean = 0;
  for (double v : a) mean += v;
  mean /= static_cast<double>(a.size());
  double sst = 0;
  for (double v : a) sst += (v - mean) * (v - mean);
  // JᵀJ summed row by row into a fixed 3×3 (no dynamic matrix product needed for 3 columns).
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < j.rows(); ++i) {
    const Eigen::Vector3d row = j.row(i).transpose();
    jtj += row * row.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(jtj);
  lu.setThreshold(1e-12);
  const double dof = static_cast<double>(y.size()) - 3.0;
  out.k1_deg = p[0];
  out.k2_per_mm = p[1];
  out.r2 = sst > 0 ? 1.0 - sse / sst : std::nan("");
  out.rmse_deg = std::sqrt(sse / static_cast<double>(y.size()));
  if (!(p[1] > 0.0)) {
    out.status = "no decay: the fitted k2 is not positive";
    return out;
  }
  if (lu.rank() < 3) {
    out.status = "ill-conditioned: k1, k2 and alpha_asym cannot be told apart by these data";
    return out;
  }
  const Eigen::Matrix3d cov = lu.inverse() * (sse / dof);
  out.k1_se = std::sqrt(std::max(0.0, cov(0, 0)));
  out.k2_se = std::sqrt(std::max(0.0, cov(1, 1)));
  out.alpha_asym_se = std::sqrt(std::max(0.0, cov(2, 2)));
  if (!std::isfinite(out.alpha_asym_se) || !std::isfinite(out.k2_se)) {
    out.status = "ill-conditioned: non-finite standard errors";
    return out;
  }
  if (!(p[0] > 0.0)) {
    out.status = "alpha does not fall with y_h (k1 <= 0): not a splitting droplet's angle";
    return out;
  }
  if (!(p[0] > 3.0 * out.k1_se)) {
    std::ostringstream m;
    m.precision(3);
    m << "no decay resolved: k1 = " << p[0] << " +- " << out.k1_se
      << " deg is not distinguishable from 0 (alpha is constant over these data)";
    out.status = m.str();
    return out;
  }
  const double decays = p[1] * range;
  if (decays < s.min_decay_lengths) {
    std::ostringstream m;
    m.precision(3);
    m << "asymptote not reached: the data span " << decays << " decay lengths (k2*range), "
      << "at least " << s.min_decay_lengths << " are needed (--fit-min-decays)";
    out.status = m.str();
    return out;
  }
  if (!(p[2] >= 0.0 && p[2] <= 180.0)) {
    out.status = "the fitted asymptote lies outside 0..180 degrees";
    return out;
  }
  out.alpha_asym_deg = p[2];
  out.converged = true;
  out.status = "converged";
  return out;
}

}  // namespace gd::tracking

#pragma GCC diagnostic pop
