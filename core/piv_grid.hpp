#pragma once
// Where the interrogation windows of one PIV pass lie (MATPIV firstpass/finalpass layout): square
// windows of `size` px stepping by size·(1 − overlap) from the top-left of the region of
// interest, as many as fit entirely inside it. In core because both `piv` and the simulator's
// ground truth (sim/render/ground_truth.hpp), which bins the true velocity on piv's grid, use it.
#include <vector>

#include <opencv2/core/types.hpp>

namespace gd {

struct WindowGrid {
  int size = 0;  // window side [px]
  int step = 0;  // distance between window starts [px]
  cv::Rect roi;  // the region the windows fill
  int nx = 0, ny = 0;

  int x0(int i) const { return roi.x + i * step; }  // first column of window i
  int y0(int j) const { return roi.y + j * step; }
  // Geometric centre of the window's pixels (pixel centres at integer coordinates). MATPIV
  // reports x0 + size/2 − 1 in 0-based terms, half a pixel short of this.
  double cx(int i) const { return x0(i) + 0.5 * (size - 1); }
  double cy(int j) const { return y0(j) + 0.5 * (size - 1); }
  std::vector<double> xs() const;
  std::vector<double> ys() const;
  std::size_t count() const { return static_cast<std::size_t>(nx) * ny; }
};

// Throws gd::Error when the window does not fit the region or the overlap is outside [0, 1).
WindowGrid make_grid(cv::Rect roi, int window, double overlap);

}  // namespace gd
