#include "tracking/edge_velocity.hpp"

#include <cmath>

namespace gd::tracking {

namespace {

struct Line {
  double slope = std::nan(""), se = std::nan("");
};

// Least-squares slope of v against t, with its standard error.
Line fit_line(const std::vector<double>& t, const std::vector<double>& v) {
  Line out;
  const double n = static_cast<double>(t.size());
  if (t.size() < 2) return out;
  double mt = 0, mv = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    mt += t[i];
    mv += v[i];
  }
  mt /= n;
  mv /= n;
  double stt = 0, stv = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    stt += (t[i] - mt) * (t[i] - mt);
    stv += (t[i] - mt) * (v[i] - mv);
  }
  if (stt <= 0) return out;
  out.slope = stv / stt;
  if (t.size() > 2) {
    double sse = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double r = v[i] - (mv + out.slope * (t[i] - mt));
      sse += r * r;
    }
    out.se = std::sqrt(sse / (n - 2.0) / stt);
  }
  return out;
}

}  // namespace

Velocities edge_velocities(const std::vector<FrameRecord>& recs, long first, long last,
                           const Calibration& cal, int min_points) {
  Velocities out;
  out.first_frame = first;
  out.last_frame = last;
  std::vector<double> t, lx, ly, rx, ry;
  for (const auto& r : recs) {
    if (r.frame < first || r.frame > last || !r.usable()) continue;
    t.push_back(static_cast<double>(r.frame));
    lx.push_back(r.left.px.x);
    ly.push_back(r.left.px.y);
    rx.push_back(r.right.px.x);
    ry.push_back(r.right.px.y);
  }
  out.points = static_cast<int>(t.size());
  if (out.points < min_points) {
    out.status = "only " + std::to_string(out.points) + " usable frames in the window, needs " +
                 std::to_string(min_points) + " (--min-velocity-frames)";
    return out;
  }
  if (!cal.has_scale() || !cal.has_fps()) {
    out.status = "velocities in mm/s need --scale and --fps";
    return out;
  }
  const double k = cal.mm_per_px * cal.fps;  // px/frame -> mm/s
  const Line a = fit_line(t, lx), b = fit_line(t, ly), c = fit_line(t, rx), d = fit_line(t, ry);
  out.left_vx = a.slope * k;
  out.left_vy = b.slope * k;
  out.right_vx = c.slope * k;
  out.right_vy = d.slope * k;
  out.v_vert_mm_s = 0.5 * (out.left_vy + out.right_vy);
  out.v_hor_mm_s = 0.5 * (out.right_vx - out.left_vx);
  out.v_vert_se = 0.5 * std::hypot(b.se, d.se) * k;
  out.v_hor_se = 0.5 * std::hypot(a.se, c.se) * k;
  if (!(out.v_vert_mm_s > 0.0)) {
    out.status = "the edges do not sink in this window: no angle from the velocities";
    return out;
  }
  out.alpha_velocity_deg = 2.0 * std::atan(out.v_hor_mm_s / out.v_vert_mm_s) * 180.0 / M_PI;
  out.valid = true;
  out.status = "ok";
  return out;
}

}  // namespace gd::tracking
