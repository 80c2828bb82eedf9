#include "tracking/zone_speed_map.hpp"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd::tracking {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double regular_spacing(const std::vector<double>& c, const std::string& where, const char* axis) {
  if (c.size() < 2)
    throw Error(where, std::string("the PIV grid has fewer than 2 vectors along ") + axis);
  const double d = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  for (std::size_t i = 1; i < c.size(); ++i)
    if (!(std::abs(c[i] - c[i - 1] - d) <= 1e-6 * std::max(1.0, std::abs(d))))
      throw Error(where, std::string("the PIV grid is not regular along ") + axis);
  if (!(d > 0)) throw Error(where, std::string("the PIV grid does not grow along ") + axis);
  return d;
}

}  // namespace

SpeedGrid speed_grid(const piv::VectorField& f, const Calibration& cal, const std::string& where) {
  SpeedGrid g;
  g.x = f.x;
  g.y = f.y;
  g.dx = regular_spacing(f.x, where, "x");
  g.dy = regular_spacing(f.y, where, "y");
  g.speed.create(f.ny(), f.nx(), CV_64F);
  const double k = cal.mm_per_px * cal.fps;  // px/frame -> mm/s
  for (int j = 0; j < f.ny(); ++j)
    for (int i = 0; i < f.nx(); ++i) {
      const std::size_t n = f.index(i, j);
      const bool ok = piv::has_value(f.flag[n]) && std::isfinite(f.u[n]) && std::isfinite(f.v[n]);
      g.speed.at<double>(j, i) = ok ? k * std::hypot(f.u[n], f.v[n]) : kNaN;
    }
  return g;
}

SpeedGrid smooth_in_time(const std::vector<SpeedGrid>& grids, std::size_t k, int n) {
  SpeedGrid out = grids.at(k);
  if (n <= 1) return out;
  out.speed = grids[k].speed.clone();
  const long h = n / 2;
  const long first = std::max(0L, static_cast<long>(k) - h);
  const long last = std::min(static_cast<long>(grids.size()) - 1, static_cast<long>(k) + h);
  for (int j = 0; j < out.speed.rows; ++j)
    for (int i = 0; i < out.speed.cols; ++i) {
      double sum = 0;
      int count = 0;
      for (long q = first; q <= last; ++q) {
        const cv::Mat& s = grids[static_cast<std::size_t>(q)].speed;
        if (s.size() != out.speed.size()) continue;  // another grid: not averaged
        const double v = s.at<double>(j, i);
        if (std::isfinite(v)) {
          sum += v;
          ++count;
        }
      }
      out.speed.at<double>(j, i) = count ? sum / count : kNaN;
    }
  return out;
}

SpeedMap interpolate_speed(const SpeedGrid& g) {
  SpeedMap m;
  const int x0 = static_cast<int>(std::ceil(g.x.front())),
            x1 = static_cast<int>(std::floor(g.x.back()));
  const int y0 = static_cast<int>(std::ceil(g.y.front())),
            y1 = static_cast<int>(std::floor(g.y.back()));
  m.origin = {x0, y0};
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  if (w < 1 || h < 1) return m;
  cv::Mat map_x(h, w, CV_32F), map_y(h, w, CV_32F);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      map_x.at<float>(r, c) = static_cast<float>((x0 + c - g.x.front()) / g.dx);
      map_y.at<float>(r, c) = static_cast<float>((y0 + r - g.y.front()) / g.dy);
    }
  cv::Mat s32;
  g.speed.convertTo(s32, CV_32F);
  // NaN corners stay NaN (an unknown vector never makes a pixel slow); the replicated border
  // only serves the last row and column, whose far neighbours have zero weight.
  cv::remap(s32, m.speed, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return m;
}

}  // namespace gd::tracking
