#include "sim/render/run_timeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace gd::sim::render {

RunTimeline::RunTimeline(const RunReader& run) : run_(run) {
  if (run.snapshots() == 0) throw Error("run", "the run file has no snapshots");
}

double RunTimeline::t_first() const {
  return run_.time(0);
}
double RunTimeline::t_last() const {
  return run_.time(run_.snapshots() - 1);
}

void RunTimeline::load(double t) {
  const std::size_t n = run_.snapshots();
  std::size_t k = 0;
  while (k + 2 < n && run_.time(k + 1) <= t) ++k;
  if (n == 1) k = 0;
  if (k == k0_) return;
  const std::size_t k1 = std::min(k + 1, n - 1);
  if (k0_ != static_cast<std::size_t>(-1) && k == k0_ + 1 && k1 != k) {
    // The usual case, marching forward: the later snapshot becomes the earlier one.
    std::swap(x0_, x1_);
    std::swap(v0_, v1_);
  } else {
    x0_ = run_.array(k, "x");
    v0_ = run_.has(snapshot_group(static_cast<long>(k)) + "/v") ? run_.array(k, "v")
                                                                : std::vector<double>{};
  }
  if (k1 != k) {
    x1_ = run_.array(k1, "x");
    v1_ = run_.has(snapshot_group(static_cast<long>(k1)) + "/v") ? run_.array(k1, "v")
                                                                 : std::vector<double>{};
  } else {
    x1_ = x0_;
    v1_ = v0_;
  }
  t0_ = run_.time(k);
  t1_ = run_.time(k1);
  k0_ = k;
  vmax_ = 0;
  for (const auto* v : {&v0_, &v1_})
    for (std::size_t i = 0; i + 2 < v->size(); i += 3)
      vmax_ = std::max(vmax_, std::sqrt((*v)[i] * (*v)[i] + (*v)[i + 1] * (*v)[i + 1] +
                                        (*v)[i + 2] * (*v)[i + 2]));
  if (x0_.size() != 3 * run_.particles() || x1_.size() != 3 * run_.particles())
    throw Error("snapshot " + std::to_string(k),
                "position array does not match the particle count");
}

double RunTimeline::max_speed(double t) {
  load(t);
  return vmax_;
}

void RunTimeline::positions(double t, double z_max, std::vector<double>& out) {
  load(t);
  const std::size_t n3 = x0_.size();
  out.resize(n3);
  const double dt = t1_ - t0_;
  const double s = dt > 0 ? std::clamp((t - t0_) / dt, 0.0, 1.0) : 0.0;
  // Hermite basis.
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  const bool hermite = dt > 0 && v0_.size() == n3 && v1_.size() == n3;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto at = [&](std::size_t j) {
    return hermite ? h00 * x0_[j] + h10 * dt * v0_[j] + h01 * x1_[j] + h11 * dt * v1_[j]
                   : (1 - s) * x0_[j] + s * x1_[j];
  };
  const long np = static_cast<long>(n3 / 3);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < np; ++i) {
    const auto j = static_cast<std::size_t>(3 * i);
    const double z = at(j + 2);
    out[j + 2] = z;
    if (z <= z_max) {
      out[j] = at(j);
      out[j + 1] = at(j + 1);
    } else {
      out[j] = out[j + 1] = nan;
      out[j + 2] = nan;
    }
  }
}

}  // namespace gd::sim::render
