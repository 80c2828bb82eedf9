#include "core/piv_grid.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace gd {

std::vector<double> WindowGrid::xs() const {
  std::vector<double> v(nx);
  for (int i = 0; i < nx; ++i) v[i] = cx(i);
  return v;
}

std::vector<double> WindowGrid::ys() const {
  std::vector<double> v(ny);
  for (int j = 0; j < ny; ++j) v[j] = cy(j);
  return v;
}

WindowGrid make_grid(cv::Rect roi, int window, double overlap) {
  if (!(overlap >= 0.0 && overlap < 1.0))
    throw Error("--overlap", "must be at least 0 and below 1, got " + std::to_string(overlap));
  if (window < 8)
    throw Error("--windows", "windows must be at least 8 px, got " + std::to_string(window));
  if (window > roi.width || window > roi.height)
    throw Error("--windows", "window of " + std::to_string(window) + " px is larger than the " +
                                 std::to_string(roi.width) + "x" + std::to_string(roi.height) +
                                 " px region analysed");
  WindowGrid g;
  g.size = window;
  g.step = std::max(1, static_cast<int>(std::lround(window * (1.0 - overlap))));
  g.roi = roi;
  g.nx = (roi.width - window) / g.step + 1;
  g.ny = (roi.height - window) / g.step + 1;
  return g;
}

}  // namespace gd
