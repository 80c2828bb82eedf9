#include "tracking/overlay.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace gd::tracking {

cv::Mat to_8bit(const cv::Mat& grey) {
  if (grey.depth() == CV_8U) return grey.clone();
  cv::Mat out;
  grey.convertTo(out, CV_8U, grey.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  return out;
}

cv::Mat draw_overlay(const cv::Mat& frame, const cv::Mat& mask, const FrameRecord& r,
                     cv::Point2d origin, const std::vector<LightParticle>& tracers) {
  cv::Mat out = to_8bit(frame);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(out, contours, -1, cv::Scalar(255), 1);
  for (const auto& t : tracers)
    cv::circle(out,
               cv::Point(static_cast<int>(std::lround(t.centre.x)),
                         static_cast<int>(std::lround(t.centre.y))),
               static_cast<int>(std::lround(t.rim_radius_px)) + 2, cv::Scalar(128), 1);
  auto mark = [&](const EdgePoint& e) {
    if (!e.valid()) return;
    const cv::Point p(static_cast<int>(std::lround(e.px.x)), static_cast<int>(std::lround(e.px.y)));
    cv::drawMarker(out, p, cv::Scalar(0), cv::MARKER_CROSS, 13, 3);
    cv::drawMarker(out, p, cv::Scalar(255), cv::MARKER_CROSS, 11, 1);
  };
  mark(r.left);
  mark(r.right);
  if (std::isfinite(origin.x)) {
    const cv::Point o(static_cast<int>(std::lround(origin.x)),
                      static_cast<int>(std::lround(origin.y)));
    cv::circle(out, o, 4, cv::Scalar(255), 1);
    if (r.left.valid()) cv::line(out, o, cv::Point(r.left.px), cv::Scalar(200), 1);
    if (r.right.valid()) cv::line(out, o, cv::Point(r.right.px), cv::Scalar(200), 1);
  }
  return out;
}

}  // namespace gd::tracking
