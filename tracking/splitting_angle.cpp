#include "tracking/splitting_angle.hpp"

#include <cmath>

namespace gd::tracking {

double splitting_angle_deg(cv::Point2d o, cv::Point2d l, cv::Point2d r) {
  const cv::Point2d a = l - o, b = r - o;
  const double cross = a.x * b.y - a.y * b.x, dot = a.dot(b);
  if (a.dot(a) == 0.0 || b.dot(b) == 0.0) return std::nan("");
  return std::atan2(std::abs(cross), dot) * 180.0 / M_PI;
}

cv::Point2d bottom_centre_origin(cv::Point2d l0, cv::Point2d r0) {
  return {0.5 * (l0.x + r0.x), 0.5 * (l0.y + r0.y)};
}

double mean_travel(cv::Point2d l0, cv::Point2d r0, cv::Point2d l, cv::Point2d r) {
  return 0.5 * ((l.y - l0.y) + (r.y - r0.y));
}

}  // namespace gd::tracking
