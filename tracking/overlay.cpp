#include "tracking/overlay.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

namespace gd::tracking {

cv::Mat to_8bit(const cv::Mat& grey) {
  if (grey.depth() == CV_8U) return grey.clone();
  cv::Mat out;
  grey.convertTo(out, CV_8U, grey.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  return out;
}

namespace {
// BGR colours that stay apart on grey footage and for the common colour blindnesses.
const cv::Scalar kOutline(80, 220, 80);   // droplet outline: green
const cv::Scalar kTracer(255, 160, 40);   // tracers: blue
const cv::Scalar kLeft(40, 40, 240);      // left leading edge: red
const cv::Scalar kRight(0, 200, 255);     // right leading edge: amber
const cv::Scalar kOrigin(255, 255, 255);  // α's origin and its legs: white

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
}  // namespace

cv::Mat draw_overlay(const cv::Mat& frame, const cv::Mat& mask, const FrameRecord& r,
                     cv::Point2d origin, const std::vector<LightParticle>& tracers) {
  cv::Mat out;
  cv::cvtColor(to_8bit(frame), out, cv::COLOR_GRAY2BGR);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(out, contours, -1, kOutline, 1);
  for (const auto& t : tracers)
    cv::circle(out,
               cv::Point(static_cast<int>(std::lround(t.centre.x)),
                         static_cast<int>(std::lround(t.centre.y))),
               static_cast<int>(std::lround(t.rim_radius_px)) + 2, kTracer, 1);
  auto mark = [&](const EdgePoint& e, const cv::Scalar& colour) {
    if (!e.valid()) return;
    const cv::Point p(static_cast<int>(std::lround(e.px.x)), static_cast<int>(std::lround(e.px.y)));
    cv::drawMarker(out, p, cv::Scalar(0, 0, 0), cv::MARKER_CROSS, 13, 3);
    cv::drawMarker(out, p, colour, cv::MARKER_CROSS, 11, 1);
  };
  if (std::isfinite(origin.x)) {
    const cv::Point o(static_cast<int>(std::lround(origin.x)),
                      static_cast<int>(std::lround(origin.y)));
    cv::circle(out, o, 4, kOrigin, 1);
    if (r.left.valid()) cv::line(out, o, cv::Point(r.left.px), kOrigin, 1);
    if (r.right.valid()) cv::line(out, o, cv::Point(r.right.px), kOrigin, 1);
  }
  mark(r.left, kLeft);
  mark(r.right, kRight);
  // The frame's time stamp and what was measured in it, so a paused video reads on its own.
  std::string text =
      std::isfinite(r.t_s) ? "t = " + fixed(r.t_s, 2) + " s" : "frame " + std::to_string(r.frame);
  if (std::isfinite(r.alpha_deg)) text += "  alpha = " + fixed(r.alpha_deg, 1) + " deg";
  if (r.n_fragments > 1) text += "  " + std::to_string(r.n_fragments) + " fragments";
  const cv::Point at(6, 18);
  cv::putText(out, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return out;
}

}  // namespace gd::tracking
