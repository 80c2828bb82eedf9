#include "validate/piv_snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gd::validate {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bilinear on a regular grid with ascending coordinates; NaN when a corner is NaN.
double bilinear(const std::vector<double>& gx, const std::vector<double>& gy,
                const std::vector<double>& val, double xq, double yq) {
  if (gx.size() < 2 || gy.size() < 2) return kNaN;
  if (xq < gx.front() || xq > gx.back() || yq < gy.front() || yq > gy.back()) return kNaN;
  const auto i1 = std::min<std::size_t>(
      gx.size() - 1,
      std::max<std::size_t>(1, std::upper_bound(gx.begin(), gx.end(), xq) - gx.begin()));
  const auto j1 = std::min<std::size_t>(
      gy.size() - 1,
      std::max<std::size_t>(1, std::upper_bound(gy.begin(), gy.end(), yq) - gy.begin()));
  const std::size_t i0 = i1 - 1, j0 = j1 - 1, nx = gx.size();
  const double wx = (xq - gx[i0]) / (gx[i1] - gx[i0]), wy = (yq - gy[j0]) / (gy[j1] - gy[j0]);
  const double a = val[j0 * nx + i0], b = val[j0 * nx + i1], c = val[j1 * nx + i0],
               d = val[j1 * nx + i1];
  return (1 - wy) * ((1 - wx) * a + wx * b) + wy * ((1 - wx) * c + wx * d);
}

}  // namespace

double PivSnapshot::u_at(double xq, double yq) const {
  return bilinear(x, y, u, xq, yq);
}
double PivSnapshot::v_at(double xq, double yq) const {
  return bilinear(x, y, v, xq, yq);
}
double PivSnapshot::speed(double xq, double yq) const {
  return std::hypot(u_at(xq, yq), v_at(xq, yq));
}

double field_spacing_mm(const piv::FieldSeries& s) {
  const auto& f = s.fields.front();
  double d = 0;
  if (f.x.size() > 1) d = std::abs(f.x[1] - f.x[0]);
  if (f.y.size() > 1) d = std::max(d, std::abs(f.y[1] - f.y[0]));
  return d * s.calibration.mm_per_px;
}

PivSnapshot sample_field(const piv::FieldSeries& series, std::size_t k, cv::Point2d origin_px,
                         cv::Point2d centre, double radius, double spacing) {
  PivSnapshot s;
  s.centre = centre;
  const auto& f = series.fields[k];
  const double mm = series.calibration.mm_per_px;
  const double rate = mm * series.calibration.fps;  // px/frame → mm/s
  // The field on its own grid in mm, NaN where the vector has no value.
  std::vector<double> gx, gy, fu(f.size(), kNaN), fv(f.size(), kNaN);
  for (double x : f.x) gx.push_back((x - origin_px.x) * mm);
  for (double y : f.y) gy.push_back((y - origin_px.y) * mm);
  for (std::size_t i = 0; i < f.size(); ++i)
    if (piv::has_value(f.flag[i])) {
      fu[i] = f.u[i] * rate;
      fv[i] = f.v[i] * rate;
    }
  const int n = static_cast<int>(std::floor(radius / spacing));
  for (int i = -n; i <= n; ++i) s.x.push_back(centre.x + i * spacing);
  for (int j = -n; j <= n; ++j) s.y.push_back(centre.y + j * spacing);
  for (double y : s.y)
    for (double x : s.x) {
      s.u.push_back(bilinear(gx, gy, fu, x, y));
      s.v.push_back(bilinear(gx, gy, fv, x, y));
    }
  return s;
}

PivSnapshot average(const std::vector<PivSnapshot>& all) {
  PivSnapshot s = all.front();
  for (std::size_t k = 1; k < all.size(); ++k)
    for (std::size_t i = 0; i < s.u.size(); ++i) {
      s.u[i] += all[k].u[i];
      s.v[i] += all[k].v[i];
    }
  for (std::size_t i = 0; i < s.u.size(); ++i) {
    s.u[i] /= static_cast<double>(all.size());
    s.v[i] /= static_cast<double>(all.size());
  }
  return s;
}

VortexPair find_vortices(const PivSnapshot& s, double radius) {
  VortexPair p;
  const std::size_t nx = s.x.size(), ny = s.y.size();
  if (nx < 3 || ny < 3) return p;
  double best_l = 0, best_r = 0, sum2 = 0, below = 0;
  int n2 = 0, nb = 0;
  bool have_l = false, have_r = false;
  for (std::size_t j = 1; j + 1 < ny; ++j)
    for (std::size_t i = 1; i + 1 < nx; ++i) {
      // ω = ∂v/∂x − ∂u/∂y by central differences.
      const double dvdx = (s.v[j * nx + i + 1] - s.v[j * nx + i - 1]) / (s.x[i + 1] - s.x[i - 1]);
      const double dudy =
          (s.u[(j + 1) * nx + i] - s.u[(j - 1) * nx + i]) / (s.y[j + 1] - s.y[j - 1]);
      const double w = dvdx - dudy;
      if (!std::isfinite(w)) continue;
      if (s.x[i] < s.centre.x && std::abs(w) > best_l) {
        best_l = std::abs(w);
        p.left = {s.x[i], s.y[j]};
        p.w_left = w;
        have_l = true;
      }
      if (s.x[i] > s.centre.x && std::abs(w) > best_r) {
        best_r = std::abs(w);
        p.right = {s.x[i], s.y[j]};
        p.w_right = w;
        have_r = true;
      }
    }
  for (std::size_t k = 0; k < s.u.size(); ++k) {
    const double sp = std::hypot(s.u[k], s.v[k]);
    if (std::isfinite(sp)) {
      sum2 += sp * sp;
      ++n2;
    }
    // The zone under the droplet (Fig. 1b's immobile zone): within a radius's width below the
    // centre, half a radius to each side.
    const double dx = s.x[k % nx] - s.centre.x, dy = s.y[k / nx] - s.centre.y;
    if (std::isfinite(sp) && dy > 0 && dy < radius && std::abs(dx) < radius / 2) {
      below += sp;
      ++nb;
    }
  }
  p.rms_speed = n2 ? std::sqrt(sum2 / n2) : kNaN;
  p.below_speed = nb ? below / nb : kNaN;
  auto circle = [&](cv::Point2d c) {
    double best = kNaN;
    for (int a = 0; a < 72; ++a) {
      const double th = a * (2 * M_PI / 72);
      const double sp = s.speed(c.x + radius * std::cos(th), c.y + radius * std::sin(th));
      if (std::isfinite(sp) && !(sp <= best)) best = sp;
    }
    return best;
  };
  p.found = have_l && have_r;
  if (p.found) {
    p.speed_left = circle(p.left);
    p.speed_right = circle(p.right);
  }
  return p;
}

}  // namespace gd::validate
