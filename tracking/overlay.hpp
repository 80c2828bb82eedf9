#pragma once
// The overlay video's frames: the footage in colour (8-bit BGR) with the droplet's outline
// (green), the tracers (blue), the left and right leading edges (red, amber), the origin of α
// with its legs (white) and a time stamp with α drawn in.
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/light_particles.hpp"
#include "tracking/track_types.hpp"

namespace gd::tracking {

cv::Mat draw_overlay(const cv::Mat& frame, const cv::Mat& droplet_mask, const FrameRecord& record,
                     cv::Point2d origin_px, const std::vector<LightParticle>& tracers);

// Any grey frame as 8-bit (16-bit scaled by 1/257).
cv::Mat to_8bit(const cv::Mat& grey);

}  // namespace gd::tracking
