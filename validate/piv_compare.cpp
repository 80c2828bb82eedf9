#include "validate/piv_compare.hpp"
#include "core/csv_writer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace gd::validate {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Field index of a repetition nearest to aligned time t, or -1.
int nearest_field(const Repetition& rep, const AlignedRep& a, double t) {
  const auto& ts = rep.piv->t_s;
  double interval = 0;
  if (ts.size() > 1) interval = (ts.back() - ts.front()) / static_cast<double>(ts.size() - 1);
  const double max_dt = std::max(0.6 * interval, a.frame_dt);
  int best = -1;
  double bd = max_dt;
  for (std::size_t k = 0; k < ts.size(); ++k)
    if (std::abs(ts[k] - a.t0 - t) <= bd) {
      bd = std::abs(ts[k] - a.t0 - t);
      best = static_cast<int>(k);
    }
  return best;
}

std::string fmt(double v, int prec = 2) {
  return format_fixed(v, prec);
}

}  // namespace

cv::Point2d droplet_centre(const SideCurves& c, const std::vector<double>& times, double t) {
  auto at = [&](const std::vector<double>& v) {
    double best = kNaN, bd = 1e300;
    for (std::size_t i = 0; i < times.size(); ++i)
      if (std::isfinite(v[i]) && std::abs(times[i] - t) < bd) {
        bd = std::abs(times[i] - t);
        best = v[i];
      }
    return best;
  };
  const cv::Point2d p{0.5 * (at(c.lx) + at(c.rx)), 0.5 * (at(c.ly) + at(c.ry))};
  return std::isfinite(p.x) && std::isfinite(p.y) ? p : cv::Point2d(0, 0);
}

PivSnapshot side_snapshot(const Side& side, const SideCurves& curves, double t, cv::Point2d centre,
                          double radius, double spacing) {
  std::vector<PivSnapshot> all;
  for (std::size_t i = 0; i < side.reps.size(); ++i) {
    const auto& rep = side.reps[i];
    if (!rep.piv) continue;
    const int k = nearest_field(rep, curves.reps[i], t);
    if (k < 0) continue;
    all.push_back(sample_field(*rep.piv, static_cast<std::size_t>(k), curves.reps[i].origin_px,
                               centre, radius, spacing));
    all.back().time_s = rep.piv->t_s[static_cast<std::size_t>(k)] - curves.reps[i].t0;
  }
  if (all.empty()) return {};
  return average(all);
}

std::vector<Metric> compare_piv(const Side& sim, const Side& exp, Comparison& cmp,
                                const Tolerances& tol) {
  Metric rms, centres, circle;
  rms.id = "piv_rms";
  rms.title = "bulk PIV near the droplet (RMS velocity difference)";
  rms.unit = "mm/s";
  centres.id = "vortex_centres";
  centres.title = "vortex centres left and right (largest distance)";
  centres.unit = "mm";
  centres.tolerance = tol.vortex_centre_mm;
  circle.id = "circle_speed";
  circle.title = "peak bulk speed on a " + fmt(tol.circle_radius_mm, 0) +
                 " mm circle around each vortex (largest relative difference)";
  circle.unit = "1";
  circle.tolerance = tol.circle_speed_relative;
  auto has_piv = [](const Side& s) {
    for (const auto& r : s.reps)
      if (r.piv) return true;
    return false;
  };
  if (!has_piv(sim) || !has_piv(exp)) {
    const std::string why =
        std::string("no PIV on the ") + (!has_piv(sim) ? "simulation" : "experiment") + " side";
    for (auto* m : {&rms, &centres, &circle}) m->not_comparable(why);
    return {rms, centres, circle};
  }
  double spacing = 0;
  for (const auto* s : {&sim, &exp})
    for (const auto& r : s->reps)
      if (r.piv) spacing = std::max(spacing, field_spacing_mm(*r.piv));
  // Matched times: the experiment's first PIV repetition's fields within the common range.
  const Repetition* ref = nullptr;
  std::size_t ref_i = 0;
  for (std::size_t i = 0; i < exp.reps.size() && !ref; ++i)
    if (exp.reps[i].piv) {
      ref = &exp.reps[i];
      ref_i = i;
    }
  std::vector<double> d_rms, speed_exp, d_left, d_right, sl_s, sr_s, sl_e, sr_e;
  bool first = true;
  for (double ts : ref->piv->t_s) {
    const double t = ts - cmp.exp.reps[ref_i].t0;
    if (t < cmp.t.front() - 1e-9 || t > cmp.t.back() + 1e-9) continue;
    // One region, around the experiment's droplet, in the common (aligned) coordinates.
    const cv::Point2d c = droplet_centre(cmp.exp, cmp.t, t);
    const PivSnapshot a = side_snapshot(sim, cmp.sim, t, c, tol.piv_region_mm, spacing);
    const PivSnapshot b = side_snapshot(exp, cmp.exp, t, c, tol.piv_region_mm, spacing);
    if (a.empty() || b.empty()) continue;
    double s2 = 0, e2 = 0;
    int n = 0;
    for (std::size_t k = 0; k < a.u.size(); ++k) {
      const double du = a.u[k] - b.u[k], dv = a.v[k] - b.v[k];
      if (!std::isfinite(du) || !std::isfinite(dv)) continue;
      s2 += du * du + dv * dv;
      e2 += b.u[k] * b.u[k] + b.v[k] * b.v[k];
      ++n;
    }
    if (n == 0) continue;
    d_rms.push_back(std::sqrt(s2 / n));
    speed_exp.push_back(std::sqrt(e2 / n));
    const VortexPair va = find_vortices(a, tol.circle_radius_mm);
    const VortexPair vb = find_vortices(b, tol.circle_radius_mm);
    if (first) {
      cmp.piv_sim = a;
      cmp.piv_exp = b;
      cmp.vortices_sim = va;
      cmp.vortices_exp = vb;
      first = false;
    }
    if (va.found && vb.found) {
      d_left.push_back(cv::norm(va.left - vb.left));
      d_right.push_back(cv::norm(va.right - vb.right));
      sl_s.push_back(va.speed_left);
      sr_s.push_back(va.speed_right);
      sl_e.push_back(vb.speed_left);
      sr_e.push_back(vb.speed_right);
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) {
        s += x;
        ++n;
      }
    return n ? s / n : kNaN;
  };
  if (d_rms.empty()) {
    for (auto* m : {&rms, &centres, &circle})
      m->not_comparable("no matched time with PIV on both sides near the droplet");
    return {rms, centres, circle};
  }
  rms.value = mean(d_rms);
  rms.experiment = mean(speed_exp);
  rms.tolerance = std::max(tol.piv_rms_relative * rms.experiment, tol.piv_rms_floor_mm_s);
  rms.test = "value ≤ max(" + fmt(tol.piv_rms_relative, 2) + " × RMS speed of the experiment, " +
             fmt(tol.piv_rms_floor_mm_s, 1) + " mm/s)";
  rms.detail = {
      {"matched_fields", d_rms.size()}, {"grid_mm", spacing}, {"region_mm", tol.piv_region_mm}};
  rms.reason = "experiment column: RMS speed of the experiment in the region";
  rms.decide();
  if (d_left.empty()) {
    centres.not_comparable("no vortex pair found on both sides");
    circle.not_comparable("no vortex pair found on both sides");
  } else {
    centres.value = std::max(mean(d_left), mean(d_right));
    centres.detail = {{"left_mm", mean(d_left)}, {"right_mm", mean(d_right)}};
    centres.decide();
    const double ls = mean(sl_s), rs = mean(sr_s), le = mean(sl_e), re = mean(sr_e);
    circle.simulation = 0.5 * (ls + rs);
    circle.experiment = 0.5 * (le + re);
    circle.value = std::max(std::abs(ls - le) / std::max(std::abs(le), 1e-9),
                            std::abs(rs - re) / std::max(std::abs(re), 1e-9));
    circle.detail = {{"simulation_left_mm_s", ls},
                     {"simulation_right_mm_s", rs},
                     {"experiment_left_mm_s", le},
                     {"experiment_right_mm_s", re}};
    circle.reason = "simulation / experiment columns: mean peak speed [mm/s]";
    circle.decide();
  }
  return {rms, centres, circle};
}

}  // namespace gd::validate
