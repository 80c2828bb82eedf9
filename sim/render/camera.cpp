#include "sim/render/camera.hpp"

#include <cmath>

#include "core/error.hpp"

namespace gd::sim::render {

CameraView::CameraView(const CameraSettings& c, const Box& box) : box_(box) {
  if (!(c.mm_per_px > 0)) throw Error("--scale", "mm per px must be positive");
  if (!(c.fps > 0)) throw Error("--fps", "frame rate must be positive");
  if (!(c.exposure_s >= 0) || c.exposure_s * c.fps > 1.0 + 1e-9)
    throw Error("--exposure", "must lie between 0 and one frame interval");
  if (!(box.width > 0 && box.height > 0)) throw Error("box", "container size must be positive");
  k_ = 1e3 / c.mm_per_px;
  const double m = c.margin_mm * 1e-3;
  x0_ = -m;
  y_top_ = box.height + m;
  size_ = c.size;
  if (size_.width <= 0 || size_.height <= 0)
    size_ = cv::Size(static_cast<int>(std::lround((box.width + 2 * m) * k_)),
                     static_cast<int>(std::lround((box.height + 2 * m) * k_)));
  if (size_.width < 8 || size_.height < 8 || size_.area() > 64LL * 1024 * 1024)
    throw Error("--size", "image of " + std::to_string(size_.width) + "x" +
                              std::to_string(size_.height) + " px is out of range");
}

}  // namespace gd::sim::render
