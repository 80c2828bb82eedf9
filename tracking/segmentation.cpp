#include "tracking/segmentation.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd::tracking {

DropletSegmenter::DropletSegmenter(const TrackerSettings& settings, double mm_per_px, cv::Mat roi,
                                   cv::Mat background)
    : s_(settings),
      px_(pixels(settings, mm_per_px)),
      roi_(std::move(roi)),
      background_(std::move(background)) {
  if (!roi_.empty() && (roi_.type() != CV_8UC1))
    throw Error("mask", "the ROI mask must be a single-channel 8-bit image");
  if (!background_.empty()) background_.convertTo(background_, CV_32F);
}

void DropletSegmenter::prepare(const cv::Mat& frame) {
  if (frame.channels() != 1) throw Error("segmentation", "expected a grey frame");
  if (!roi_.empty() && roi_.size() != frame.size())
    throw Error("mask", "the ROI mask is " + std::to_string(roi_.cols) + "x" +
                            std::to_string(roi_.rows) + " px, the frames " +
                            std::to_string(frame.cols) + "x" + std::to_string(frame.rows));
  if (!background_.empty() && background_.size() != frame.size())
    throw Error("background", "the background frame's size differs from the footage's");
  frame.convertTo(f_, CV_32F);
  if (!background_.empty()) {
    cv::subtract(f_, background_, f_);
    cv::max(f_, 0.0, f_);
  }
}

Segmentation DropletSegmenter::segment(const cv::Mat& frame) {
  prepare(frame);
  const cv::Mat& f = f_;
  const auto& g = s_.segmentation;
  if (!calibrated_) {
    zone_ = border_zone(f.size(), roi_);
    cv::Mat roi_box(f.size(), CV_32F, cv::Scalar(1.0));
    if (!roi_.empty()) {
      if (cv::countNonZero(roi_) == 0) throw Error("mask", "the ROI mask selects no pixel");
      not_roi_ = roi_ == 0;
      roi_box.setTo(0.0, not_roi_);
    }
    // Normalised by the ROI pixels under the box, so the fraction is right at the ROI's edge.
    cv::boxFilter(roi_box, roi_box, CV_32F, {px_.window_px, px_.window_px}, {-1, -1}, false,
                  cv::BORDER_CONSTANT);
    inv_roi_box_ = 1.0 / cv::max(roi_box, 1e-6f);
    disc_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {px_.morphology_px, px_.morphology_px});
    const LightLevels lv = light_levels_otsu(f, roi_);
    white_ = g.white.otsu ? lv.light : g.white.value;
    dark_ = lv.dark;
  }
  Segmentation out;
  cv::compare(f, white_, white_px_, cv::CMP_GT);
  if (!not_roi_.empty()) white_px_.setTo(0, not_roi_);
  // Before the tracers are erased: the detector takes pieces of a band a particle or two thick
  // for isolated tracers.
  white_px_.copyTo(out.white);
  // Isolated tracers: light discs of the bulk-particle size with dark surroundings. Where more
  // than half of a box two particles wide is white no particle can be isolated: the detector
  // skips those centres (the droplet's inside).
  if (g.remove_tracers && px_.bulk_px >= 2.0) {
    LightParticleParams lp;
    lp.diameter_px = px_.bulk_px;
    lp.lighting = g.lighting;
    const int k = std::max(3, static_cast<int>(std::lround(2.0 * px_.bulk_px)) | 1);
    cv::boxFilter(white_px_, dense_, CV_8U, {k, k});  // mean of 0/255: 128 = half white
    cv::compare(dense_, 128, dense_, cv::CMP_LT);
    const auto found = detect_light_particles(f, lp, {dark_, white_}, roi_, light_ws_, dense_);
    for (const auto& q : found) {
      if (!q.isolated) continue;
      out.tracers.push_back(q);
      cv::circle(white_px_,
                 cv::Point(static_cast<int>(std::lround(q.centre.x)),
                           static_cast<int>(std::lround(q.centre.y))),
                 static_cast<int>(std::ceil(0.6 * px_.bulk_px + 1.0)), cv::Scalar(0), cv::FILLED);
    }
  }
  white_px_.convertTo(white_f_, CV_32F, 1.0 / 255.0);
  cv::boxFilter(white_f_, frac_, CV_32F, {px_.window_px, px_.window_px}, {-1, -1}, false,
                cv::BORDER_CONSTANT);
  cv::multiply(frac_, inv_roi_box_, frac_);
  if (!calibrated_) {
    if (g.fraction.otsu) {
      cv::Mat f8, bin;
      frac_.convertTo(f8, CV_8U, 255.0);
      std::vector<uchar> vals;
      vals.reserve(f8.total());
      for (int y = 0; y < f8.rows; ++y)
        for (int x = 0; x < f8.cols; ++x)
          if (roi_.empty() || roi_.at<uchar>(y, x)) vals.push_back(f8.at<uchar>(y, x));
      const cv::Mat v(vals, false);
      const double t =
          cv::threshold(v.reshape(1, 1), bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
      fraction_ = std::clamp(t / 255.0, g.fraction_min, g.fraction_max);
    } else {
      fraction_ = g.fraction.value;
    }
    calibrated_ = true;
  }
  cv::compare(frac_, fraction_, mask_, cv::CMP_GT);
  if (!not_roi_.empty()) mask_.setTo(0, not_roi_);
  cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, disc_);
  cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, disc_);
  if (!not_roi_.empty()) mask_.setTo(0, not_roi_);
  out.components = find_components(mask_, px_.min_area_px, zone_);
  cv::compare(out.components.labels, 0, out.mask, cv::CMP_GT);
  // Tracers inside the droplet are droplet particles seen at a gap, not tracers.
  std::erase_if(out.tracers, [&](const LightParticle& q) {
    const int x = std::clamp(static_cast<int>(std::lround(q.centre.x)), 0, f.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(q.centre.y)), 0, f.rows - 1);
    return out.mask.at<uchar>(y, x) != 0;
  });
  return out;
}

}  // namespace gd::tracking
