#include "validate/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace gd::validate {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TimeOrigin time_origin_from_string(const std::string& s) {
  if (s == "start") return TimeOrigin::Start;
  if (s == "motion") return TimeOrigin::Motion;
  if (s == "footage") return TimeOrigin::Footage;
  throw Error("time_origin", "'" + s + "': expected start, motion or footage");
}
SpaceOrigin space_origin_from_string(const std::string& s) {
  if (s == "droplet") return SpaceOrigin::Droplet;
  if (s == "calibration") return SpaceOrigin::Calibration;
  throw Error("space_origin", "'" + s + "': expected droplet or calibration");
}
const char* to_string(TimeOrigin o) {
  return o == TimeOrigin::Start ? "start" : o == TimeOrigin::Motion ? "motion" : "footage";
}
const char* to_string(SpaceOrigin o) {
  return o == SpaceOrigin::Droplet ? "droplet" : "calibration";
}

void mean_std(const std::vector<double>& v, double& mean, double& sd) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  mean = n ? s / n : kNaN;
  sd = kNaN;
  if (n < 2) return;
  double q = 0;
  for (double x : v)
    if (std::isfinite(x)) q += (x - mean) * (x - mean);
  sd = std::sqrt(q / (n - 1));
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq,
                   double max_gap) {
  if (x.empty() || !std::isfinite(xq) || xq < x.front() || xq > x.back()) return kNaN;
  auto it = std::lower_bound(x.begin(), x.end(), xq);
  std::size_t j = static_cast<std::size_t>(it - x.begin());
  if (j < x.size() && x[j] == xq) return y[j];
  if (j == 0) return kNaN;
  const std::size_t i = j - 1;
  if (x[j] - x[i] > max_gap || !std::isfinite(y[i]) || !std::isfinite(y[j])) return kNaN;
  const double w = (xq - x[i]) / (x[j] - x[i]);
  return y[i] + w * (y[j] - y[i]);
}

AlignedRep align(const Repetition& rep, const AlignSettings& s) {
  const auto& d = rep.data();
  const Calibration& cal = rep.track->calibration;
  AlignedRep a;
  a.mm_per_px = cal.mm_per_px;
  a.frame_dt = cal.has_fps() ? 1.0 / cal.fps : kNaN;
  a.origin_px = s.space == SpaceOrigin::Droplet ? d.origin_px : cal.origin_px;
  if (!std::isfinite(a.origin_px.x)) a.origin_px = cal.origin_px;
  if (d.records.empty()) throw Error(rep.track->folder.string(), rep.label + ": no frames");
  double t0 = s.time == TimeOrigin::Footage ? 0.0 : d.records.front().t_s;
  if (s.time == TimeOrigin::Motion) {
    t0 = kNaN;
    for (std::size_t k = 0; k < d.records.size(); ++k)
      if (std::isfinite(d.y_h_mm[k]) && std::abs(d.y_h_mm[k]) >= s.motion_threshold_mm) {
        t0 = d.records[k].t_s;
        break;
      }
    if (!std::isfinite(t0))
      throw Error(rep.track->folder.string(),
                  rep.label + ": the droplet never moves " + std::to_string(s.motion_threshold_mm) +
                      " mm, so there is no first motion to align on (time origin 'start' works)");
  }
  if (!std::isfinite(t0))
    throw Error(rep.track->folder.string(), rep.label + ": frames carry no time (no fps)");
  a.t0 = t0;
  const double k = cal.mm_per_px;
  for (std::size_t i = 0; i < d.records.size(); ++i) {
    const auto& r = d.records[i];
    const bool ok = r.usable();
    a.t.push_back(r.t_s - t0);
    a.lx.push_back(ok ? (r.left.px.x - a.origin_px.x) * k : kNaN);
    a.ly.push_back(ok ? (r.left.px.y - a.origin_px.y) * k : kNaN);
    a.rx.push_back(ok ? (r.right.px.x - a.origin_px.x) * k : kNaN);
    a.ry.push_back(ok ? (r.right.px.y - a.origin_px.y) * k : kNaN);
    a.y_h.push_back(ok ? d.y_h_mm[i] : kNaN);
    a.alpha.push_back(ok ? r.alpha_deg : kNaN);
    a.n_fragments.push_back(r.n_fragments);
  }
  for (const auto& e : d.splits) {
    a.split_t.push_back(e.time_s - t0);
    a.split_generation.push_back(e.generation);
  }
  // Only the first split's α(y_h) is a splitting-angle curve; the repetition's fit range says where
  // it ends (or its last frame before a second-generation split).
  double y_lo = -std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  if (std::isfinite(d.fit.y_min_mm) && std::isfinite(d.fit.y_max_mm)) {
    y_lo = d.fit.y_min_mm;
    y_hi = d.fit.y_max_mm;
  }
  double t_stop = std::numeric_limits<double>::infinity();
  for (const auto& e : d.splits)
    if (e.generation >= 2) t_stop = std::min(t_stop, e.time_s - t0);
  for (std::size_t i = 0; i < a.t.size(); ++i)
    if (std::isfinite(a.alpha[i]) && std::isfinite(a.y_h[i]) && a.y_h[i] >= y_lo &&
        a.y_h[i] <= y_hi && a.t[i] < t_stop) {
      a.fit_y.push_back(a.y_h[i]);
      a.fit_alpha.push_back(a.alpha[i]);
    }
  return a;
}

}  // namespace gd::validate
