#pragma once
// Carrying a vector field from one pass's grid to another point set: bilinear between vector
// centres (MATPIV's interp2 'linear' onto the next grid), held constant beyond the outermost
// centres, missing (NaN) corners left out of the weights.
#include <vector>

#include <opencv2/core/mat.hpp>

#include "piv/window_grid.hpp"

namespace gd::piv {

class GridSampler {
 public:
  GridSampler(const WindowGrid& g, const std::vector<double>& u, const std::vector<double>& v);
  // NaN when all four surrounding vectors are missing.
  cv::Point2d at(double x, double y) const;
  // The field at every pixel of an image of `size` (CV_32F), for window deformation; missing
  // vectors must have been filled before.
  void dense(cv::Size size, cv::Mat& dx, cv::Mat& dy) const;

 private:
  struct Axis {
    int i0;
    double w;  // weight of i0 + 1
  };
  Axis axis(double p, double c0, int n) const;
  const WindowGrid& g_;
  const std::vector<double>& u_;
  const std::vector<double>& v_;
};

}  // namespace gd::piv
