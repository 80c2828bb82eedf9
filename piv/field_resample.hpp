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

// The deformation predictor (docs/piv.md, "Where the accuracy went"): the vectors of a pass are
// window averages, and the corrector of the next pass measures the window average of what the
// predictor left. A bilinear predictor is piecewise flat in its gradient, so inside a vortex core
// its window average differs from its value at the window centre by a few tenths of a pixel;
// this interpolant is cubic (Catmull–Rom, third-order) and continues the field linearly beyond
// the outermost centres (two ghost nodes each side), so shear reaches the image edges. Written
// out rather than cv::remap(INTER_CUBIC) because remap quantises positions to 1/32 of a cell,
// i.e. half a pixel at a 16 px step. Missing vectors must have been filled before.
class CubicGridField {
 public:
  CubicGridField(const WindowGrid& g, const std::vector<double>& u, const std::vector<double>& v);
  cv::Point2d at(double x, double y) const;
  void dense(cv::Size size, cv::Mat& dx, cv::Mat& dy, int threads) const;

 private:
  static constexpr int kGhost = 4;
  struct Tap {
    int i0;  // first of the four nodes (padded index)
    double w[4];
  };
  Tap tap(double p, double c0, int n) const;
  int nx_, ny_;  // padded
  double cx0_, cy0_, step_;
  std::vector<double> u_, v_;  // padded, row-major
};

}  // namespace gd::piv
