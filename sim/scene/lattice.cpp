#include "sim/scene/lattice.hpp"

#include <cmath>

namespace gd::sim {

namespace {

std::vector<double> axis(double lo, double hi, double s, bool aligned) {
  std::vector<double> v;
  if (s <= 0 || hi < lo) return v;
  // A little slack so points exactly on the region's edge count as inside.
  const double eps = 1e-9 * s;
  if (aligned) {
    for (double k = std::ceil((lo - eps) / s); k * s <= hi + eps; k += 1) v.push_back(k * s);
  } else {
    for (double k = 0; lo + k * s <= hi + eps; k += 1) v.push_back(lo + k * s);
  }
  return v;
}

}  // namespace

std::vector<Vec3> jittered_lattice(const LatticeSpec& spec, Random& rng) {
  const auto xs = axis(spec.lo.x, spec.hi.x, spec.spacing, spec.origin_aligned);
  const auto ys = axis(spec.lo.y, spec.hi.y, spec.spacing, spec.origin_aligned);
  const auto zs = axis(spec.lo.z, spec.hi.z, spec.spacing, spec.origin_aligned);
  std::vector<Vec3> p;
  p.reserve(xs.size() * ys.size() * zs.size());
  for (double y : ys)
    for (double z : zs)
      for (double x : xs) {
        Vec3 q{x, y, z};
        if (spec.jitter > 0) {
          q.x += rng.uniform(-spec.jitter, spec.jitter);
          q.y += rng.uniform(-spec.jitter, spec.jitter);
          q.z += rng.uniform(-spec.jitter, spec.jitter);
        }
        p.push_back(q);
      }
  return p;
}

}  // namespace gd::sim
