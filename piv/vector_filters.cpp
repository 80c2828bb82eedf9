#include "piv/vector_filters.hpp"

#include <algorithm>
#include <cmath>

namespace gd::piv {

namespace {

double median_of(std::vector<double>& a) {
  const std::size_t n = a.size(), h = n / 2;
  std::nth_element(a.begin(), a.begin() + h, a.end());
  if (n % 2) return a[h];
  const double hi = a[h];
  return 0.5 * (hi + *std::max_element(a.begin(), a.begin() + h));
}

// The present neighbours (8-neighbourhood, clipped at the grid edge) of vector (i, j). With
// `edge_extrapolation`, a neighbour whose mirror image across (i, j) lies outside the grid
// stands in by its linear extrapolation to (i, j), 2·u(δ) − u(2δ), where that exists: on a
// border the neighbourhood is one-sided, so in any gradient its median sits a whole grid step
// of the gradient away from the centre (a shear of 0.04/frame at a 16 px step: 0.64 px) and
// the normalised median test rejected every border vector (docs/piv.md).
void neighbours(int nx, int ny, int i, int j, const std::vector<double>& u,
                const std::vector<double>& v, std::vector<double>& nu, std::vector<double>& nv,
                bool edge_extrapolation = false) {
  nu.clear();
  nv.clear();
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      if (!di && !dj) continue;
      const int a = i + di, b = j + dj;
      if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
      const std::size_t k = static_cast<std::size_t>(b) * nx + a;
      if (std::isnan(u[k]) || std::isnan(v[k])) continue;
      const int ma = i - di, mb = j - dj, fa = i + 2 * di, fb = j + 2 * dj;
      if (edge_extrapolation && (ma < 0 || mb < 0 || ma >= nx || mb >= ny) && fa >= 0 && fb >= 0 &&
          fa < nx && fb < ny) {
        const std::size_t f = static_cast<std::size_t>(fb) * nx + fa;
        if (!std::isnan(u[f]) && !std::isnan(v[f])) {
          nu.push_back(2 * u[k] - u[f]);
          nv.push_back(2 * v[k] - v[f]);
          continue;
        }
      }
      nu.push_back(u[k]);
      nv.push_back(v[k]);
    }
}

// Calls test(c, nu, nv) for every present vector c with at least two present neighbours
// (nu, nv) and marks it rejected where the test says so.
template <typename Test>
Rejects reject_by_neighbours(int nx, int ny, const std::vector<double>& u,
                             const std::vector<double>& v, Test test,
                             bool edge_extrapolation = false) {
  Rejects r(u.size(), 0);
  std::vector<double> nu, nv;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx + i;
      if (std::isnan(u[c]) || std::isnan(v[c])) continue;
      neighbours(nx, ny, i, j, u, v, nu, nv, edge_extrapolation);
      if (nu.size() < 2) continue;
      r[c] = test(c, nu, nv);
    }
  return r;
}

}  // namespace

Rejects global_outliers(const std::vector<double>& u, const std::vector<double>& v, double k) {
  Rejects r(u.size(), 0);
  double su = 0, sv = 0, su2 = 0, sv2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (std::isnan(u[i]) || std::isnan(v[i])) continue;
    su += u[i];
    sv += v[i];
    su2 += u[i] * u[i];
    sv2 += v[i] * v[i];
    ++n;
  }
  if (n < 2) return r;
  const double mu = su / n, mv = sv / n;
  const double sdu = std::sqrt(std::max(0.0, (su2 - su * mu) / (n - 1.0)));
  const double sdv = std::sqrt(std::max(0.0, (sv2 - sv * mv) / (n - 1.0)));
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (std::isnan(u[i]) || std::isnan(v[i])) continue;
    r[i] = std::abs(u[i] - mu) > k * sdu || std::abs(v[i] - mv) > k * sdv;
  }
  return r;
}

Rejects local_median_outliers(int nx, int ny, const std::vector<double>& u,
                              const std::vector<double>& v, double k) {
  return reject_by_neighbours(nx, ny, u, v, [&](std::size_t c, auto& nu, auto& nv) {
    const std::size_t n = nu.size();
    double mu = 0, mv = 0;
    for (std::size_t q = 0; q < n; ++q) mu += nu[q], mv += nv[q];
    mu /= n;
    mv /= n;
    double var = 0;
    for (std::size_t q = 0; q < n; ++q)
      var += (nu[q] - mu) * (nu[q] - mu) + (nv[q] - mv) * (nv[q] - mv);
    const double sigma = std::sqrt(var / (n - 1.0));
    const double medu = median_of(nu), medv = median_of(nv);
    return std::abs(u[c] - medu) > k * sigma || std::abs(v[c] - medv) > k * sigma;
  });
}

Rejects normalized_median_outliers(int nx, int ny, const std::vector<double>& u,
                                   const std::vector<double>& v, double threshold, double epsilon) {
  auto test = [&](std::vector<double>& a, double x0) {
    const double m = median_of(a);
    for (double& x : a) x = std::abs(x - m);
    const double rm = median_of(a);
    return std::abs(x0 - m) / (rm + epsilon) > threshold;
  };
  return reject_by_neighbours(
      nx, ny, u, v,
      [&](std::size_t c, auto& nu, auto& nv) { return test(nu, u[c]) || test(nv, v[c]); }, true);
}

std::size_t remove(const Rejects& r, std::vector<double>& u, std::vector<double>& v) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] && !std::isnan(u[i])) {
      u[i] = v[i] = std::nan("");
      ++n;
    }
  return n;
}

}  // namespace gd::piv
