#pragma once
// The image-analysis data currency (docs/architecture.md): one grey frame, its index and time.
#include <limits>

#include <opencv2/core/mat.hpp>

namespace gd {

struct Frame {
  cv::Mat image;  // CV_8UC1 or CV_16UC1
  long index = 0;
  double time_s = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace gd
