#include "tracking/repetition_average.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace gd::tracking {

AlphaCurve average_on_grid(const std::vector<AlphaSeries>& repetitions, double step) {
  if (!(step > 0.0)) throw Error("--grid-step-mm", "must be positive");
  AlphaCurve out;
  if (repetitions.empty()) return out;
  // Common range: from the largest start to the smallest end over the repetitions.
  double lo = -std::numeric_limits<double>::infinity(),
         hi = std::numeric_limits<double>::infinity();
  for (const auto& r : repetitions) {
    double a = INFINITY, b = -INFINITY;
    for (std::size_t i = 0; i < r.y_mm.size(); ++i)
      if (std::isfinite(r.y_mm[i]) && std::isfinite(r.alpha_deg[i])) {
        a = std::min(a, r.y_mm[i]);
        b = std::max(b, r.y_mm[i]);
      }
    if (!std::isfinite(a)) return out;  // a repetition with no data: no common range
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  if (!(hi > lo)) return out;
  const long first = static_cast<long>(std::floor(lo / step)),
             last = static_cast<long>(std::floor(hi / step));
  const std::size_t nbins = static_cast<std::size_t>(last - first + 1);
  std::vector<std::vector<double>> per_bin(nbins);
  for (const auto& r : repetitions) {
    std::vector<double> sum(nbins, 0.0);
    std::vector<int> cnt(nbins, 0);
    for (std::size_t i = 0; i < r.y_mm.size(); ++i) {
      if (!std::isfinite(r.y_mm[i]) || !std::isfinite(r.alpha_deg[i])) continue;
      const long b = static_cast<long>(std::floor(r.y_mm[i] / step)) - first;
      if (b < 0 || b >= static_cast<long>(nbins)) continue;
      sum[static_cast<std::size_t>(b)] += r.alpha_deg[i];
      ++cnt[static_cast<std::size_t>(b)];
    }
    for (std::size_t b = 0; b < nbins; ++b)
      if (cnt[b]) per_bin[b].push_back(sum[b] / cnt[b]);
  }
  for (std::size_t b = 0; b < nbins; ++b) {
    const auto& v = per_bin[b];
    if (v.size() != repetitions.size()) continue;  // a bin some run skipped is not common
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double var = 0;
    for (double x : v) var += (x - m) * (x - m);
    out.y_mm.push_back((static_cast<double>(first) + static_cast<double>(b) + 0.5) * step);
    out.mean_deg.push_back(m);
    out.std_deg.push_back(v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0.0);
    out.repetitions.push_back(static_cast<int>(v.size()));
  }
  return out;
}

}  // namespace gd::tracking
