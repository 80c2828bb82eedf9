#pragma once
// Droplet segmentation (docs/architecture.md, Tracker; Metzger et al. SM S1): the white droplet
// particles form a dense white region, the 10 % white tracers in the black bulk are sparse. Pixels
// above a white threshold are counted over a box a few bulk-particle diameters wide; where the
// local white fraction is high the pixel belongs to the droplet. Isolated tracers found by the
// light-particle detector are erased first, so even a cluster of tracers cannot fill a box.
// Then morphological opening and closing and connected components above a minimum area.
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/components.hpp"
#include "tracking/light_particles.hpp"
#include "tracking/settings.hpp"

namespace gd::tracking {

struct Segmentation {
  cv::Mat mask;  // CV_8U, 255 = droplet
  Components components;
  std::vector<LightParticle> tracers;  // isolated light particles outside the droplet
  cv::Mat white;  // CV_8U, 255 = white pixel (tracers included): the particle-scale view
};

class DropletSegmenter {
 public:
  // `roi` (CV_8U, optional): non-zero = analysed. `background` (optional, the frames' size and
  // depth): subtracted from every frame before anything else.
  DropletSegmenter(const TrackerSettings& settings, double mm_per_px, cv::Mat roi = {},
                   cv::Mat background = {});

  // Otsu thresholds are taken from the first frame segmented and kept for the later ones.
  Segmentation segment(const cv::Mat& frame);

  bool calibrated() const { return calibrated_; }
  double white_threshold() const { return white_; }
  double fraction_threshold() const { return fraction_; }
  double dark_level() const { return dark_; }
  const PixelSettings& px() const { return px_; }
  const cv::Mat& roi() const { return roi_; }
  const cv::Mat& border() const { return zone_; }  // find_components()' border zone

 private:
  void prepare(const cv::Mat& frame);
  TrackerSettings s_;
  PixelSettings px_;
  cv::Mat roi_, not_roi_, background_, zone_, inv_roi_box_, disc_;
  // Per-frame buffers, reused: a video's frames all have one size.
  cv::Mat f_, white_px_, white_f_, frac_, mask_, dense_;
  LightParticleWorkspace light_ws_;
  bool calibrated_ = false;
  double white_ = 0.0, fraction_ = 0.0, dark_ = 0.0;
};

}  // namespace gd::tracking
