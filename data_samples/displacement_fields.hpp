#pragma once
// Named displacement fields [px/frame] for synthetic clips, with the parameters as text so a
// clip's ground truth can be regenerated from its command line.
#include <string>

#include <opencv2/core/types.hpp>

#include "core/synthetic_particles.hpp"

namespace gd::samples {

struct FieldSpec {
  std::string kind = "uniform";  // uniform | shear | vortex | rotation
  cv::Point2d shift{2.0, 1.0};   // uniform: (u, v) px/frame; added to every other kind too
  double shear = 0.05;           // shear: du/dy [1/frame]
  double circulation = 2000.0;   // vortex: Γ [px²/frame] (Oseen)
  double core_px = 30.0;         // vortex: core radius r_c [px]
  double omega = 0.01;           // rotation: rad/frame
  cv::Point2d centre{-1, -1};    // vortex/rotation/shear centre, default image centre
};

DisplacementField make_field(const FieldSpec& spec, cv::Size image);

}  // namespace gd::samples
