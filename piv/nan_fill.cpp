#include "piv/nan_fill.hpp"

#include <cmath>

namespace gd::piv {

std::size_t fill_missing(int nx, int ny, std::vector<double>& u, std::vector<double>& v,
                         const std::vector<char>& frozen) {
  const std::size_t n = static_cast<std::size_t>(nx) * ny;
  auto is_frozen = [&](std::size_t k) { return !frozen.empty() && frozen[k]; };
  auto missing = [&](std::size_t k) { return std::isnan(u[k]) || std::isnan(v[k]); };
  std::vector<int> count(n, 0);
  std::vector<std::size_t> batch;
  std::vector<double> nu, nv;
  std::size_t filled = 0;
  for (;;) {
    int best = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * nx + i;
        count[k] = 0;
        if (!missing(k) || is_frozen(k)) continue;
        int c = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = i + di, b = j + dj;
            if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
            const std::size_t q = static_cast<std::size_t>(b) * nx + a;
            c += !missing(q) && !is_frozen(q);
          }
        count[k] = c;
        best = std::max(best, c);
      }
    if (best == 0) break;
    batch.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (count[k] == best) batch.push_back(k);
    nu.assign(batch.size(), 0.0);
    nv.assign(batch.size(), 0.0);
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const int i = static_cast<int>(batch[b] % nx), j = static_cast<int>(batch[b] / nx);
      double su = 0, sv = 0;
      int c = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int a = i + di, bb = j + dj;
          if (a < 0 || bb < 0 || a >= nx || bb >= ny) continue;
          const std::size_t q = static_cast<std::size_t>(bb) * nx + a;
          if (missing(q) || is_frozen(q)) continue;
          su += u[q];
          sv += v[q];
          ++c;
        }
      nu[b] = su / c;
      nv[b] = sv / c;
    }
    for (std::size_t b = 0; b < batch.size(); ++b) {
      u[batch[b]] = nu[b];
      v[batch[b]] = nv[b];
    }
    filled += batch.size();
  }
  return filled;
}

}  // namespace gd::piv
