#pragma once
// Test-local helpers: synthetic pairs with a known displacement, the truth on the PIV grid,
// and error statistics over the vectors that carry a value.
#include <cmath>
#include <vector>

#include "core/synthetic_particles.hpp"
#include "piv/vector_field.hpp"

namespace gd::piv::test {

struct Pair {
  cv::Mat a, b;
};

inline ParticleImageParams default_particles(cv::Size size, std::uint64_t seed) {
  ParticleImageParams p;
  p.size = size;
  p.diameter_px = 2.5;
  p.density_ppp = 0.03;
  p.noise_sigma = 2.0;
  p.seed = seed;
  p.margin_px = 24;
  return p;
}

inline Pair make_pair_images(const ParticleImageParams& p, const DisplacementField& f) {
  ParticleImageGenerator g(p);
  Pair out;
  out.a = g.render();
  g.advance(f);
  out.b = g.render();
  return out;
}

// The generator moves a particle from q to q + D(q), D(q) = f(q + f(q)/2) (RK2). The
// displacement "at" x is that of the particle whose path is centred on x: q + D(q)/2 = x.
inline cv::Point2d central_truth(const DisplacementField& f, cv::Point2d x) {
  auto D = [&](cv::Point2d q) { return f(q + 0.5 * f(q)); };
  cv::Point2d q = x - 0.5 * f(x);
  for (int it = 0; it < 20; ++it) q = x - 0.5 * D(q);
  return D(q);
}

struct ErrorStats {
  double rms = 0, bias_u = 0, bias_v = 0, max_abs = 0;
  std::size_t n = 0;
  double valid_fraction = 0;
};

// Errors over vectors with a value (valid only when `valid_only`), against central_truth,
// leaving out vectors whose centre is within `border` px of the image edge.
inline ErrorStats field_errors(const VectorField& f, const DisplacementField& truth,
                               bool valid_only = true, double border = 0, cv::Size size = {}) {
  ErrorStats s;
  double sum2 = 0;
  std::size_t total = 0, valid = 0;
  for (int j = 0; j < f.ny(); ++j)
    for (int i = 0; i < f.nx(); ++i) {
      if (border > 0 && (f.x[i] < border || f.y[j] < border || f.x[i] > size.width - border ||
                         f.y[j] > size.height - border))
        continue;
      const std::size_t k = f.index(i, j);
      ++total;
      if (f.flag[k] == VectorFlag::Valid) ++valid;
      if (valid_only ? f.flag[k] != VectorFlag::Valid : !has_value(f.flag[k])) continue;
      const cv::Point2d t = central_truth(truth, {f.x[i], f.y[j]});
      const double eu = f.u[k] - t.x, ev = f.v[k] - t.y;
      sum2 += eu * eu + ev * ev;
      s.bias_u += eu;
      s.bias_v += ev;
      s.max_abs = std::max({s.max_abs, std::abs(eu), std::abs(ev)});
      ++s.n;
    }
  if (s.n) {
    s.rms = std::sqrt(sum2 / s.n);  // of the error vector magnitude
    s.bias_u /= s.n;
    s.bias_v /= s.n;
  }
  s.valid_fraction = total ? static_cast<double>(valid) / total : 0.0;
  return s;
}

}  // namespace gd::piv::test
