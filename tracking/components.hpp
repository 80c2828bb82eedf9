#pragma once
// Droplet components of one frame: 8-connected regions of the droplet mask above a minimum
// area, labelled 1..n, with the facts the tracker needs about each.
#include <vector>

#include <opencv2/core/mat.hpp>

namespace gd::tracking {

struct Component {
  int label = 0;  // 1-based, the value in Components::labels
  double area_px = 0.0;
  cv::Rect bbox;
  cv::Point2d centroid;
  bool touches_border = false;  // reaches the image edge or leaves the ROI
};

struct Components {
  cv::Mat labels;               // CV_32S, 0 = background
  std::vector<Component> list;  // list[i].label == i + 1
  const Component* largest() const;
};

// `border_zone` (CV_8U, may be empty): pixels where a component counts as touching the border;
// the outermost image pixels always do.
Components find_components(const cv::Mat& mask, double min_area_px, const cv::Mat& border_zone);

// The components of a label image already numbered 1..n (CV_32S, 0 = background), with their
// facts; `border_zone` as above.
Components components_from_labels(cv::Mat labels, int n, const cv::Mat& border_zone);

// The zone of find_components(): the image's outer ring plus the pixels next to the outside of
// the ROI (empty ROI = the ring only).
cv::Mat border_zone(cv::Size size, const cv::Mat& roi);

}  // namespace gd::tracking
