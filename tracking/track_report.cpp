#include "tracking/track_report.hpp"

#include <cmath>

#include "tracking/exp_fit.hpp"

namespace gd::tracking {

namespace {

void mean_sd(const std::vector<double>& v, double& mean, double& sd) {
  mean = sd = kNaN;
  if (v.empty()) return;
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  mean = m;
  if (v.size() < 2) return;
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  sd = std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

TrackReport make_report(std::vector<RepetitionResult> repetitions, const TrackerSettings& s,
                        const Calibration& cal) {
  TrackReport rep;
  for (auto& r : repetitions) analyse_repetition(r, s, cal);
  rep.repetitions = std::move(repetitions);
  rep.no_split = true;
  for (const auto& r : rep.repetitions) rep.no_split = rep.no_split && r.no_split;
  if (rep.repetitions.size() == 1) {
    rep.fit = rep.repetitions.front().fit;
    const Velocities& v = rep.repetitions.front().velocities;
    rep.velocities = {v.valid,     v.status,   v.v_vert_mm_s, v.v_hor_mm_s,   v.alpha_velocity_deg,
                      v.v_vert_se, v.v_hor_se, kNaN,          v.valid ? 1 : 0};
    return rep;
  }
  std::vector<AlphaSeries> series;
  for (const auto& r : rep.repetitions) series.push_back(r.alpha);
  rep.mean = average_on_grid(series, s.fit.grid_step_mm);
  bool any_split = false;
  for (const auto& r : rep.repetitions) any_split = any_split || !r.no_split;
  if (!any_split && s.fit.require_split) {
    rep.fit.status = "no split detected in any run: alpha is no splitting angle";
  } else if (rep.mean.y_mm.empty()) {
    rep.fit.status = "the repetitions share no common y_h range to average over";
  } else {
    rep.fit = fit_splitting_angle(rep.mean.y_mm, rep.mean.mean_deg, s.fit);
  }
  std::vector<double> vv, vh, av;
  for (const auto& r : rep.repetitions) {
    if (!r.velocities.valid) continue;
    vv.push_back(r.velocities.v_vert_mm_s);
    vh.push_back(r.velocities.v_hor_mm_s);
    if (std::isfinite(r.velocities.alpha_velocity_deg))
      av.push_back(r.velocities.alpha_velocity_deg);
  }
  auto& v = rep.velocities;
  v.repetitions = static_cast<int>(vv.size());
  v.valid = !vv.empty();
  v.status = v.valid
                 ? "mean over " + std::to_string(vv.size()) + " repetitions"
                 : "no run has velocities" +
                       (rep.repetitions.empty() ? std::string()
                                                : ": " + rep.repetitions.front().velocities.status);
  mean_sd(vv, v.v_vert_mm_s, v.v_vert_sd);
  mean_sd(vh, v.v_hor_mm_s, v.v_hor_sd);
  mean_sd(av, v.alpha_velocity_deg, v.alpha_velocity_sd);
  return rep;
}

}  // namespace gd::tracking
