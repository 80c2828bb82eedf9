#include "tracking/zone_picture.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/checked_file.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/png_codec.hpp"

namespace gd::tracking {

namespace {

const cv::Scalar kInk(0, 0, 0), kZone(255, 255, 255), kDroplet(40, 40, 230),
    kUnknown(150, 150, 150);
constexpr int kLeft = 70, kRight = 110, kTop = 36, kBottom = 52;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.42;

cv::Mat colour_map(const cv::Mat& speed, double vmax) {
  cv::Mat grey(speed.size(), CV_8U), known(speed.size(), CV_8U);
  for (int y = 0; y < speed.rows; ++y)
    for (int x = 0; x < speed.cols; ++x) {
      const float v = speed.at<float>(y, x);
      known.at<std::uint8_t>(y, x) = std::isfinite(v) ? 255 : 0;
      grey.at<std::uint8_t>(y, x) =
          cv::saturate_cast<std::uint8_t>(std::isfinite(v) ? 255.0 * v / vmax : 0.0);
    }
  cv::Mat bgr;
  cv::applyColorMap(grey, bgr, cv::COLORMAP_VIRIDIS);
  bgr.setTo(kUnknown, known == 0);
  return bgr;
}

// About n round steps over [a, b].
double nice_step(double a, double b, int n) {
  const double raw = std::abs(b - a) / std::max(1, n);
  if (!(raw > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string label(double v, double step) {
  std::ostringstream s;
  s.precision(step < 1 ? 1 : std::abs(step - std::round(step)) > 1e-9 ? 1 : 0);
  s << std::fixed << (std::abs(v) < 1e-9 ? 0.0 : v);
  return s.str();
}

void text(cv::Mat& img, const std::string& t, cv::Point at, bool centre = false) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(t, kFont, kFontScale, 1, &base);
  if (centre) at.x -= sz.width / 2;
  cv::putText(img, t, at, kFont, kFontScale, kInk, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat render_zone_picture(const SpeedMap& shown, const ZoneResult& z, const DropletUnderside& u,
                            const Calibration& cal, double vmax, double threshold,
                            const std::string& title) {
  const cv::Mat& sp = shown.speed;
  if (sp.empty()) throw Error("picture", "no speed map to draw");
  if (!z.mask.empty() && (z.mask.size() != sp.size() || z.map.origin != shown.origin))
    throw Error("picture", "the zone's mask is not on the speed map's grid");
  vmax = vmax > 0 ? vmax : 1.0;
  const int k = std::max(1, static_cast<int>(std::ceil(600.0 / std::max(sp.cols, sp.rows))));
  cv::Mat map;
  cv::resize(colour_map(sp, vmax), map, {}, k, k, cv::INTER_NEAREST);
  // Image px -> picture px inside the map (pixel centres).
  auto to_pic = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>(std::lround((p.x - shown.origin.x) * k + 0.5 * k)),
                     static_cast<int>(std::lround((p.y - shown.origin.y) * k + 0.5 * k)));
  };
  if (!z.mask.empty() && cv::countNonZero(z.mask) > 0) {
    cv::Mat big;
    cv::resize(z.mask, big, {}, k, k, cv::INTER_NEAREST);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(big, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(map, contours, -1, kZone, 2, cv::LINE_AA);
  }
  if (u.valid()) {
    // The underside the zone was measured against: the mask's profile where it has one.
    std::vector<cv::Point> line;
    const double step = u.follows_mask()
                            ? (u.right.x - u.left.x) / static_cast<double>(u.rise.size())
                            : (u.right.x - u.left.x) / 2;
    for (double x = u.left.x; x < u.right.x; x += step) line.push_back(to_pic({x, u.y_at(x)}));
    line.push_back(to_pic(u.right));
    cv::polylines(map, line, false, kDroplet, 2, cv::LINE_AA);
    cv::circle(map, to_pic(u.left), 5, kDroplet, cv::FILLED, cv::LINE_AA);
    cv::circle(map, to_pic(u.right), 5, kDroplet, cv::FILLED, cv::LINE_AA);
  }
  cv::Mat pic(map.rows + kTop + kBottom, map.cols + kLeft + kRight, CV_8UC3,
              cv::Scalar(255, 255, 255));
  map.copyTo(pic(cv::Rect(kLeft, kTop, map.cols, map.rows)));
  cv::rectangle(pic, cv::Rect(kLeft - 1, kTop - 1, map.cols + 2, map.rows + 2), kInk, 1);
  text(pic, title, {kLeft + 40, kTop - 12});

  // Axes in mm through the calibration (image axes in px without a scale).
  const bool mm = cal.has_scale();
  auto coord = [&](double x, double y) { return mm ? cal.to_mm({x, y}) : cv::Point2d(x, y); };
  const double x0 = shown.origin.x, x1 = shown.origin.x + sp.cols - 1;
  const double y0 = shown.origin.y, y1 = shown.origin.y + sp.rows - 1;
  {
    const double a = coord(x0, y0).x, b = coord(x1, y0).x, step = nice_step(a, b, 8);
    for (double v = std::ceil(std::min(a, b) / step) * step; v <= std::max(a, b) + 1e-9;
         v += step) {
      const double x = x0 + (v - a) / (b - a) * (x1 - x0);
      const int px = kLeft + static_cast<int>(std::lround((x - x0) * k + 0.5 * k));
      cv::line(pic, {px, kTop + map.rows}, {px, kTop + map.rows + 5}, kInk, 1);
      text(pic, label(v, step), {px, kTop + map.rows + 20}, true);
    }
    text(pic, mm ? "x [mm]" : "x [px]", {kLeft + map.cols / 2, kTop + map.rows + 42}, true);
  }
  {
    const double a = coord(x0, y0).y, b = coord(x0, y1).y, step = nice_step(a, b, 8);
    for (double v = std::ceil(std::min(a, b) / step) * step; v <= std::max(a, b) + 1e-9;
         v += step) {
      const double y = y0 + (v - a) / (b - a) * (y1 - y0);
      const int py = kTop + static_cast<int>(std::lround((y - y0) * k + 0.5 * k));
      cv::line(pic, {kLeft - 5, py}, {kLeft, py}, kInk, 1);
      text(pic, label(v, step), {6, py + 4});
    }
    text(pic, mm ? "y [mm]" : "y [px]", {6, kTop - 12 + 0 * map.rows});
  }
  // Colour bar with the threshold marked.
  const int bx = kLeft + map.cols + 20, bw = 16, bh = map.rows;
  cv::Mat ramp(bh, 1, CV_8U);
  for (int y = 0; y < bh; ++y)
    ramp.at<std::uint8_t>(y, 0) = cv::saturate_cast<std::uint8_t>(255.0 * (bh - 1 - y) / (bh - 1));
  cv::Mat bar;
  cv::applyColorMap(ramp, bar, cv::COLORMAP_VIRIDIS);
  cv::resize(bar, bar, {bw, bh}, 0, 0, cv::INTER_NEAREST);
  bar.copyTo(pic(cv::Rect(bx, kTop, bw, bh)));
  cv::rectangle(pic, cv::Rect(bx - 1, kTop - 1, bw + 2, bh + 2), kInk, 1);
  const double step = nice_step(0, vmax, 5);
  for (double v = 0; v <= vmax + 1e-9; v += step) {
    const int py = kTop + static_cast<int>(std::lround((1.0 - v / vmax) * (bh - 1)));
    text(pic, label(v, step), {bx + bw + 4, py + 4});
  }
  if (threshold < vmax) {
    const int py = kTop + static_cast<int>(std::lround((1.0 - threshold / vmax) * (bh - 1)));
    cv::line(pic, {bx - 4, py}, {bx + bw + 2, py}, kZone, 2);
    cv::line(pic, {bx - 4, py}, {bx + bw + 2, py}, kInk, 1);
  }
  text(pic, mm ? "mm/s" : "px/frame", {bx - 4, kTop + bh + 20});
  return pic;
}

void write_zone_picture(const std::filesystem::path& png, const cv::Mat& picture,
                        const std::string& display) {
  const std::vector<std::uint8_t> bytes = encode_png(picture, display);
  write_file_checked(
      png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), display);
}

}  // namespace gd::tracking
