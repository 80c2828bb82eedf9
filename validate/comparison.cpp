#include "validate/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "tracking/exp_fit.hpp"
#include "validate/mask_compare.hpp"
#include "validate/piv_compare.hpp"

namespace gd::validate {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v, int prec = 2) {
  return format_fixed(v, prec);
}

std::vector<double> column_at(const SideCurves& c, const std::vector<double>& times,
                              std::vector<double> AlignedRep::*member, std::vector<double>* sd) {
  std::vector<double> mean(times.size(), kNaN);
  if (sd) sd->assign(times.size(), kNaN);
  for (std::size_t i = 0; i < times.size(); ++i) {
    std::vector<double> v;
    for (const auto& r : c.reps)
      v.push_back(interpolate(r.t, r.*member, times[i], 3.5 * r.frame_dt));
    double m = kNaN, s = kNaN;
    mean_std(v, m, s);
    mean[i] = m;
    if (sd) (*sd)[i] = s;
  }
  return mean;
}

double rms(const std::vector<double>& d) {
  double s = 0;
  int n = 0;
  for (double x : d)
    if (std::isfinite(x)) {
      s += x * x;
      ++n;
    }
  return n ? std::sqrt(s / n) : kNaN;
}

}  // namespace

SideCurves side_curves(const Side& side, const AlignSettings& align) {
  SideCurves c;
  for (const auto& r : side.reps) c.reps.push_back(validate::align(r, align));
  c.t_begin = -std::numeric_limits<double>::infinity();
  c.t_end = std::numeric_limits<double>::infinity();
  for (const auto& r : c.reps) {
    c.t_begin = std::max(c.t_begin, r.t_begin());
    c.t_end = std::min(c.t_end, r.t_end());
  }
  // α(y_h): the repetitions on one grid (Fig. 6a), then the side's fit.
  std::vector<tracking::AlphaSeries> series;
  for (const auto& r : c.reps) series.push_back({r.fit_y, r.fit_alpha});
  if (c.reps.size() == 1) {
    c.alpha.y_mm = series[0].y_mm;
    c.alpha.mean_deg = series[0].alpha_deg;
    c.alpha.std_deg.assign(series[0].y_mm.size(), kNaN);
  } else {
    c.alpha = tracking::average_on_grid(series, align.y_step_mm);
  }
  // The folder's own fit and velocities stand for the side only when the side is the whole
  // folder: one repetition of a folder that holds several (a pair of the null) is its own.
  bool one_folder = side.reps[0].track->repetitions.size() == side.reps.size();
  for (const auto& r : side.reps) one_folder = one_folder && r.track == side.reps[0].track;
  if (one_folder) {
    // The tracker's own fit of this folder (of the mean curve when it holds several repetitions).
    c.fit = side.reps[0].track->fit;
  } else if (c.alpha.y_mm.size() >= 3) {
    tracking::FitSettings fs;
    c.fit = tracking::fit_splitting_angle(c.alpha.y_mm, c.alpha.mean_deg, fs);
  } else {
    c.fit.status = "the repetitions share no y_h range";
  }
  // Velocities: the folder's figures, or the mean over the folders' repetitions.
  std::vector<double> vv, vh;
  if (one_folder) {
    const auto& v = side.reps[0].track->velocities;
    c.velocities_valid = v.valid;
    c.v_vert = v.v_vert_mm_s;
    c.v_hor = v.v_hor_mm_s;
    c.v_vert_sd = v.v_vert_sd;
    c.v_hor_sd = v.v_hor_sd;
  } else {
    for (const auto& r : side.reps) {
      const auto& v = r.data().velocities;
      if (!v.valid) continue;
      vv.push_back(v.v_vert_mm_s);
      vh.push_back(v.v_hor_mm_s);
    }
    c.velocities_valid = !vv.empty();
    mean_std(vv, c.v_vert, c.v_vert_sd);
    mean_std(vh, c.v_hor, c.v_hor_sd);
  }
  return c;
}

Comparison compare_sides(const Side& sim, const Side& exp, const AlignSettings& align,
                         const Tolerances& tol) {
  if (sim.reps.empty() || exp.reps.empty()) throw Error("sides", "a side has no repetition");
  Comparison cmp;
  cmp.sim = side_curves(sim, align);
  cmp.exp = side_curves(exp, align);
  const double t0 = std::max(cmp.sim.t_begin, cmp.exp.t_begin);
  const double t1 = std::min(cmp.sim.t_end, cmp.exp.t_end);
  double dt = align.dt_s;
  if (dt <= 0) {
    dt = 0;
    for (const auto* c : {&cmp.sim, &cmp.exp})
      for (const auto& r : c->reps) dt = std::max(dt, r.frame_dt);
  }
  if (!(t1 > t0) || !(dt > 0) || (t1 - t0) / dt < 1.0)
    throw Error("time", "the sides do not overlap in time after alignment (simulation " +
                            fmt(cmp.sim.t_begin) + "..." + fmt(cmp.sim.t_end) + " s, experiment " +
                            fmt(cmp.exp.t_begin) + "..." + fmt(cmp.exp.t_end) + " s, time origin " +
                            to_string(align.time) + ")");
  for (double t = t0; t <= t1 + 1e-9; t += dt) cmp.t.push_back(t);
  for (auto* c : {&cmp.sim, &cmp.exp}) {
    c->lx = column_at(*c, cmp.t, &AlignedRep::lx, &c->lx_sd);
    c->ly = column_at(*c, cmp.t, &AlignedRep::ly, &c->ly_sd);
    c->rx = column_at(*c, cmp.t, &AlignedRep::rx, &c->rx_sd);
    c->ry = column_at(*c, cmp.t, &AlignedRep::ry, &c->ry_sd);
    // Splits within the common time range, per repetition; the k-th split time averaged.
    double count = 0;
    std::vector<std::vector<double>> kth;
    for (const auto& r : c->reps) {
      std::vector<double> ts;
      for (double t : r.split_t)
        if (t <= t1 + 1e-9) ts.push_back(t);
      std::sort(ts.begin(), ts.end());
      count += static_cast<double>(ts.size());
      for (std::size_t k = 0; k < ts.size(); ++k) {
        if (kth.size() <= k) kth.emplace_back();
        kth[k].push_back(ts[k]);
      }
    }
    c->splits_per_rep = count / static_cast<double>(c->reps.size());
    c->split_times.clear();
    for (const auto& v : kth) {
      if (v.size() * 2 < c->reps.size()) break;  // a split that most repetitions show
      double m = 0, s = 0;
      mean_std(v, m, s);
      c->split_times.push_back(m);
    }
  }

  // Droplet shape: masks at matched times.
  cmp.metrics.push_back(compare_masks(sim, exp, cmp, tol, cmp.masks));

  {  // Leading-edge trajectories.
    Metric m;
    m.id = "trajectory_rms";
    m.title = "leading-edge trajectories (RMS distance)";
    m.unit = "mm";
    m.tolerance = tol.trajectory_rms_mm;
    std::vector<double> d;
    for (std::size_t i = 0; i < cmp.t.size(); ++i) {
      d.push_back(std::hypot(cmp.sim.lx[i] - cmp.exp.lx[i], cmp.sim.ly[i] - cmp.exp.ly[i]));
      d.push_back(std::hypot(cmp.sim.rx[i] - cmp.exp.rx[i], cmp.sim.ry[i] - cmp.exp.ry[i]));
    }
    m.value = rms(d);
    int n = 0;
    for (double x : d) n += std::isfinite(x);
    m.detail = {{"edge_points", n}, {"times", cmp.t.size()}, {"dt_s", dt}};
    if (n == 0)
      m.not_comparable("no common time at which both sides have usable edges");
    else
      m.decide();
    cmp.metrics.push_back(m);
  }

  {  // α(y_h) over the common range.
    Metric m;
    m.id = "alpha_rms";
    m.title = "splitting angle alpha(y_h) (RMS difference over the common y_h range)";
    m.unit = "deg";
    m.tolerance = tol.alpha_rms_deg;
    const auto& a = cmp.sim.alpha;
    const auto& b = cmp.exp.alpha;
    if (a.y_mm.size() < 2 || b.y_mm.size() < 2) {
      m.not_comparable(std::string("no alpha(y_h) curve on the ") +
                       (a.y_mm.size() < 2 ? "simulation" : "experiment") + " side");
    } else {
      const double y0 = std::max(a.y_mm.front(), b.y_mm.front());
      const double y1 = std::min(a.y_mm.back(), b.y_mm.back());
      std::vector<double> d;
      for (double y = y0; y <= y1 + 1e-9; y += align.y_step_mm) {
        // Each side's curve is sampled at its own points; the gap allowed is a few grid steps.
        const double sa = interpolate(a.y_mm, a.mean_deg, y, 5.0 * align.y_step_mm + 2.0);
        const double sb = interpolate(b.y_mm, b.mean_deg, y, 5.0 * align.y_step_mm + 2.0);
        cmp.alpha_y.push_back(y);
        cmp.alpha_sim.push_back(sa);
        cmp.alpha_exp.push_back(sb);
        d.push_back(sa - sb);
      }
      m.value = rms(d);
      m.detail = {{"y_h_range_mm", {y0, y1}}, {"points", d.size()}};
      if (d.size() < 3)
        m.not_comparable("the alpha(y_h) curves share less than 3 grid steps of y_h");
      else
        m.decide();
    }
    cmp.metrics.push_back(m);
  }

  {  // α_asym against the combined standard error.
    Metric m;
    m.id = "alpha_asym";
    m.title = "asymptotic splitting angle alpha_asym (difference)";
    m.unit = "deg";
    const auto& fa = cmp.sim.fit;
    const auto& fb = cmp.exp.fit;
    m.simulation = fa.converged ? fa.alpha_asym_deg : kNaN;
    m.experiment = fb.converged ? fb.alpha_asym_deg : kNaN;
    if (!fa.converged || !fb.converged) {
      m.not_comparable(
          std::string("no alpha_asym on the ") +
          (!fa.converged ? "simulation side: " + fa.status : "experiment side: " + fb.status));
    } else {
      const double se = std::hypot(fa.alpha_asym_se, fb.alpha_asym_se);
      m.value = std::abs(fa.alpha_asym_deg - fb.alpha_asym_deg);
      m.tolerance = std::max(tol.alpha_asym_sigma * se, tol.alpha_asym_floor_deg);
      m.test = "|difference| ≤ max(" + fmt(tol.alpha_asym_sigma, 1) +
               " × combined standard error, " + fmt(tol.alpha_asym_floor_deg, 1) + "°)";
      m.detail = {{"combined_se_deg", se},
                  {"simulation_se_deg", fa.alpha_asym_se},
                  {"experiment_se_deg", fb.alpha_asym_se},
                  {"sigmas", se > 0 ? m.value / se : kNaN}};
      m.decide();
    }
    cmp.metrics.push_back(m);
  }

  {  // Split count.
    Metric m;
    m.id = "split_count";
    m.title = "number of splits (mean per repetition, common time range)";
    m.unit = "splits";
    m.simulation = cmp.sim.splits_per_rep;
    m.experiment = cmp.exp.splits_per_rep;
    m.value = std::abs(m.simulation - m.experiment);
    m.tolerance = tol.split_count;
    m.detail = {{"until_s", t1}};
    m.decide();
    cmp.metrics.push_back(m);
  }

  {  // Split times, matched in order.
    Metric m;
    m.id = "split_times";
    m.title = "split times (RMS difference, matched in order)";
    m.unit = "s";
    m.tolerance = tol.split_time_s;
    const std::size_t n = std::min(cmp.sim.split_times.size(), cmp.exp.split_times.size());
    if (n == 0) {
      m.not_comparable(std::string("no split on the ") +
                       (cmp.sim.split_times.empty() ? "simulation" : "experiment") + " side");
    } else {
      std::vector<double> d;
      for (std::size_t k = 0; k < n; ++k)
        d.push_back(cmp.sim.split_times[k] - cmp.exp.split_times[k]);
      m.value = rms(d);
      m.simulation = cmp.sim.split_times[0];
      m.experiment = cmp.exp.split_times[0];
      m.detail = {{"matched", n},
                  {"simulation_s", cmp.sim.split_times},
                  {"experiment_s", cmp.exp.split_times}};
      m.decide();
    }
    cmp.metrics.push_back(m);
  }

  for (int vert = 1; vert >= 0; --vert) {  // Leading-edge velocities (Fig. 7).
    Metric m;
    m.id = vert ? "v_vert" : "v_hor";
    m.title =
        vert ? "vertical leading-edge velocity v_vert" : "horizontal leading-edge velocity v_hor";
    m.unit = "mm/s";
    if (!cmp.sim.velocities_valid || !cmp.exp.velocities_valid) {
      m.not_comparable(std::string("no velocities on the ") +
                       (!cmp.sim.velocities_valid ? "simulation" : "experiment") + " side");
    } else {
      m.simulation = vert ? cmp.sim.v_vert : cmp.sim.v_hor;
      m.experiment = vert ? cmp.exp.v_vert : cmp.exp.v_hor;
      m.value = std::abs(m.simulation - m.experiment);
      m.tolerance =
          std::max(tol.velocity_relative * std::abs(m.experiment), tol.velocity_floor_mm_s);
      m.test = "|difference| ≤ max(" + fmt(tol.velocity_relative, 2) + " × |experiment|, " +
               fmt(tol.velocity_floor_mm_s, 1) + " mm/s)";
      m.decide();
    }
    cmp.metrics.push_back(m);
  }

  for (auto& m : compare_piv(sim, exp, cmp, tol)) cmp.metrics.push_back(std::move(m));
  return cmp;
}

}  // namespace gd::validate
