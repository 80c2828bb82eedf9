#pragma once
// The lab camera of the paper (II.A: a Photron camera at 50 Hz looking through the front PMMA
// wall of the pseudo-2D bed, front light) as a model: where the container appears in the image,
// which beads it sees, how long its shutter is open, its sensor. The camera is fixed in the lab
// while the container vibrates by δ(t) = A sin 2πft, so a bead at container-frame height y is
// imaged at lab height y + δ(t). See docs/rendering.md.
#include <cstdint>
#include <string>

#include <opencv2/core/types.hpp>

#include "core/bead_drawing.hpp"
#include "sim/dem/walls.hpp"

namespace gd::sim::render {

struct CameraSettings {
  double mm_per_px = 0.39;
  double fps = 50.0;
  double exposure_s = 0.002;  // shutter open time, centred on the frame time
  int substeps = 0;           // exposure sub-steps; 0: enough that nothing moves > 0.5 px per
  double max_substep_px = 0.5;
  double margin_mm = 0.0;       // the view reaches this far beyond the container on every side
  cv::Size size{0, 0};          // 0×0: the container and its margins
  double layer_depth_mm = 1.7;  // beads whose centre lies within this of the front wall are seen
  double tracer_fraction = 0.1;
  std::uint64_t tracer_seed = 0;  // 0: the scenario's seed
  bool back_light = false;
  Appearance look = Appearance::front_light();
  SensorModel sensor;
  double t_start = -1;  // first frame [s]; < 0: the first snapshot
  double t_end = -1;    // no frame after this [s]; < 0: the last snapshot
  int max_frames = -1;  // < 0: all
};

// Image geometry: lab metres to pixels (pixel centres at integer coordinates, y down).
class CameraView {
 public:
  CameraView(const CameraSettings& c, const Box& box);
  cv::Size size() const { return size_; }
  double px_per_m() const { return k_; }
  double x_px(double x_lab) const { return (x_lab - x0_) * k_ - 0.5; }
  double y_px(double y_lab) const { return (y_top_ - y_lab) * k_ - 0.5; }
  const Box& box() const { return box_; }

 private:
  Box box_;
  cv::Size size_;
  double k_ = 0, x0_ = 0, y_top_ = 0;
};

}  // namespace gd::sim::render
