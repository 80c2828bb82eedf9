#pragma once
// Where not to measure: a mask image (non-zero = masked, as MATPIV's msk and the demo's
// mask.pgm), polygons (interior masked) and a rectangular region of interest.
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace gd::piv {

// Reads a mask image; gd::Error naming the file when unreadable or not of `frame_size`.
cv::Mat read_mask(const std::string& path, cv::Size frame_size);

// "x1,y1;x2,y2;x3,y3" in image pixels -> polygon; gd::Error naming `key` when malformed.
std::vector<cv::Point2d> parse_polygon(const std::string& text, const std::string& key);

// Adds the polygon's interior to `mask` (CV_8U, created zero-filled when empty).
void add_polygon(cv::Mat& mask, cv::Size frame_size, const std::vector<cv::Point2d>& polygon);

// "x,y,w,h" -> rectangle, checked to lie inside the frame; gd::Error naming `key` otherwise.
cv::Rect parse_roi(const std::string& text, cv::Size frame_size, const std::string& key);

}  // namespace gd::piv
