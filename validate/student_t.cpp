#include "validate/student_t.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace gd::validate {

double student_t_within(double t, int dof) {
  // Abramowitz & Stegun 26.7.3 (odd dof) and 26.7.4 (even dof): P(|T| ≤ t) as a finite sum in
  // θ = atan(t / √dof), exact for whole degrees of freedom.
  const double theta = std::atan(t / std::sqrt(static_cast<double>(dof)));
  const double c2 = std::cos(theta) * std::cos(theta), s = std::sin(theta);
  if (dof % 2 == 0) {
    double term = 1.0, sum = 1.0;
    for (int k = 2; k <= dof - 2; k += 2) {
      term *= c2 * (k - 1) / k;
      sum += term;
    }
    return s * sum;
  }
  if (dof == 1) return 2.0 * theta / std::numbers::pi;
  double term = std::cos(theta), sum = term;
  for (int k = 3; k <= dof - 2; k += 2) {
    term *= c2 * (k - 1) / k;
    sum += term;
  }
  return 2.0 / std::numbers::pi * (theta + s * sum);
}

double student_t_quantile(double coverage, int dof) {
  if (dof < 1 || !(coverage < 1.0)) return std::numeric_limits<double>::infinity();
  if (!(coverage > 0.0)) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (student_t_within(hi, dof) < coverage) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_within(mid, dof) < coverage ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace gd::validate
