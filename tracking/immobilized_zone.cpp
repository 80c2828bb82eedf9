#include "tracking/immobilized_zone.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd::tracking {

void ZoneSettings::validate() const {
  if (!(threshold_mm_s > 0) || !std::isfinite(threshold_mm_s))
    throw Error("zone.threshold_mm_s", "must be a positive speed");
  if (!(touch_spacings >= 0) || !std::isfinite(touch_spacings))
    throw Error("zone.touch_spacings", "must be >= 0");
  if (smooth_fields < 1 || smooth_fields % 2 == 0)
    throw Error("zone.smooth_fields", "must be an odd number >= 1 (a centred average)");
}

const char* to_string(ZoneFlag f) {
  switch (f) {
    case ZoneFlag::Ok:
      return "ok";
    case ZoneFlag::NoDroplet:
      return "no droplet";
    case ZoneFlag::NoZone:
      return "no zone";
    case ZoneFlag::Border:
      return "border";
  }
  return "?";
}

namespace {

// The droplet's own vectors (above the chord, within a grid spacing of the span) take the value
// of the first vector beneath them: droplet particles follow the walls (Fig. 2b) and would
// otherwise pass their slowness to the bulk pixels just below the underside through the
// bilinear interpolation, widening the zone by a band along the whole underside.
SpeedGrid without_droplet(const SpeedGrid& grid, const DropletUnderside& u) {
  SpeedGrid g = grid;
  g.speed = grid.speed.clone();
  for (int i = 0; i < g.speed.cols; ++i) {
    const double x = g.x[static_cast<std::size_t>(i)];
    if (x < u.left.x - g.dx || x > u.right.x + g.dx) continue;
    const double yc = u.y_at(std::clamp(x, u.left.x, u.right.x));
    int j0 = 0;
    while (j0 < g.speed.rows && g.y[static_cast<std::size_t>(j0)] < yc) ++j0;
    if (j0 >= g.speed.rows) continue;
    for (int j = 0; j < j0; ++j) g.speed.at<double>(j, i) = g.speed.at<double>(j0, i);
  }
  return g;
}

}  // namespace

ZoneResult find_immobilized_zone(const SpeedGrid& grid, const DropletUnderside& u,
                                 const ZoneSettings& s, double mm_per_px) {
  ZoneResult r;
  if (!u.valid()) {
    r.map = interpolate_speed(grid);
    r.mask = cv::Mat::zeros(r.map.speed.size(), CV_8U);
    r.flag = ZoneFlag::NoDroplet;
    return r;
  }
  r.map = interpolate_speed(without_droplet(grid, u));
  const cv::Mat& sp = r.map.speed;
  r.mask = cv::Mat::zeros(sp.size(), CV_8U);
  cv::Mat slow = cv::Mat::zeros(sp.size(), CV_8U);
  const double touch = s.touch_spacings * grid.dy;
  long domain = 0;
  for (int y = 0; y < sp.rows; ++y)
    for (int x = 0; x < sp.cols; ++x) {
      const double X = r.map.origin.x + x, Y = r.map.origin.y + y;
      if (X < u.left.x || X > u.right.x || Y < u.y_at(X)) continue;
      ++domain;
      const float v = sp.at<float>(y, x);
      if (std::isfinite(v) && v < s.threshold_mm_s) slow.at<std::uint8_t>(y, x) = 1;
    }
  if (domain == 0) {
    r.flag = ZoneFlag::NoDroplet;
    return r;
  }
  cv::Mat labels;
  cv::connectedComponents(slow, labels, 4, CV_32S);
  // Components with a pixel within `touch` below the underside are the zone.
  std::unordered_set<int> touching;
  for (int y = 0; y < sp.rows; ++y)
    for (int x = 0; x < sp.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0) continue;
      const double X = r.map.origin.x + x, Y = r.map.origin.y + y;
      if (Y - u.y_at(X) <= touch) touching.insert(l);
    }
  long n = 0;
  int min_x = sp.cols, max_x = -1;
  double depth_px = 0;
  bool border = false;
  for (int y = 0; y < sp.rows; ++y)
    for (int x = 0; x < sp.cols; ++x) {
      if (!touching.count(labels.at<int>(y, x))) continue;
      r.mask.at<std::uint8_t>(y, x) = 255;
      ++n;
      min_x = std::min(min_x, x);
      max_x = std::max(max_x, x);
      const double X = r.map.origin.x + x, Y = r.map.origin.y + y;
      depth_px = std::max(depth_px, Y + 0.5 - u.y_at(X));
      border = border || x == 0 || y == 0 || x == sp.cols - 1 || y == sp.rows - 1;
    }
  if (n == 0) {
    r.flag = ZoneFlag::NoZone;
    return r;
  }
  r.area_mm2 = static_cast<double>(n) * mm_per_px * mm_per_px;
  r.depth_mm = depth_px * mm_per_px;
  r.width_mm = (max_x - min_x + 1) * mm_per_px;
  double sum = 0;
  for (int j = 0; j < grid.speed.rows; ++j)
    for (int i = 0; i < grid.speed.cols; ++i) {
      const int x =
          static_cast<int>(std::lround(grid.x[static_cast<std::size_t>(i)])) - r.map.origin.x;
      const int y =
          static_cast<int>(std::lround(grid.y[static_cast<std::size_t>(j)])) - r.map.origin.y;
      if (x < 0 || y < 0 || x >= sp.cols || y >= sp.rows || !r.mask.at<std::uint8_t>(y, x))
        continue;
      ++r.n_vectors;
      sum += grid.speed.at<double>(j, i);
    }
  r.mean_speed_mm_s = r.n_vectors ? sum / r.n_vectors : kNaN;
  r.flag = border ? ZoneFlag::Border : ZoneFlag::Ok;
  return r;
}

}  // namespace gd::tracking
