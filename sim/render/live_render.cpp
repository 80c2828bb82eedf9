#include "sim/render/live_render.hpp"

#include <cmath>

namespace gd::sim::render {

namespace {

std::vector<double> by_id(const System& s, const std::vector<double>& v) {
  std::vector<double> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[static_cast<std::size_t>(s.id[i])] = v[i];
  return out;
}

std::vector<std::int32_t> types_by_id(const System& s) {
  std::vector<std::int32_t> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    out[static_cast<std::size_t>(s.id[i])] = static_cast<std::int32_t>(s.type[i]);
  return out;
}

}  // namespace

LiveRender::LiveRender(const ClipOptions& o, const Scenario& sc, const Simulation& sim) {
  const System& s = sim.system();
  rec_ = std::make_unique<ClipRecorder>(o, sc, by_id(s, s.radius), types_by_id(s), sim.time(),
                                        static_cast<double>(sc.steps) * sc.dt);
  half_dt_ = 0.5 * sc.dt;
}

void LiveRender::observe(const Simulation& sim) {
  const System& s = sim.system();
  while (!rec_->done()) {
    if (rec_->needs_plan()) {
      double vmax = 0;
      for (std::size_t i = 0; i < s.size(); ++i)
        vmax = std::max(vmax,
                        std::sqrt(s.v[i].x * s.v[i].x + s.v[i].y * s.v[i].y + s.v[i].z * s.v[i].z));
      rec_->plan(vmax);
    }
    if (sim.time() + half_dt_ < rec_->next_time()) return;
    xyz_.resize(3 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto j = 3 * static_cast<std::size_t>(s.id[i]);
      xyz_[j] = s.x[i].x;
      xyz_[j + 1] = s.x[i].y;
      xyz_[j + 2] = s.x[i].z;
    }
    rec_->supply(xyz_);
  }
}

void LiveRender::finish() {
  rec_->finish();
}

}  // namespace gd::sim::render
