#pragma once
// The bulk speed of a PIV field as the immobilized zone reads it (docs/zone.md): per vector in
// mm/s on the field's regular grid, optionally averaged over neighbouring fields, and between
// vector centres per image pixel (bilinear), so the zone's outline falls between grid points.
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/calibration.hpp"
#include "piv/vector_field.hpp"

namespace gd::tracking {

struct SpeedGrid {
  std::vector<double> x, y;   // vector centres [px], as in the VectorField
  double dx = 0.0, dy = 0.0;  // grid spacing [px]
  cv::Mat speed;              // ny × nx, CV_64F, mm/s; NaN where the vector has no value
};

// |(u, v)| through the calibration (mm_per_px and fps required). Throws gd::Error naming
// `where` when the grid is not regular or has fewer than 2 × 2 vectors.
SpeedGrid speed_grid(const piv::VectorField& f, const Calibration& calibration,
                     const std::string& where);

// Mean speed of fields k − n/2 .. k + n/2 (those that exist), vector by vector over the
// fields where it has a value; n = 1 returns field k.
SpeedGrid smooth_in_time(const std::vector<SpeedGrid>& grids, std::size_t k, int n);

// Speed per image pixel over the grid's hull (pixels ceil(x0)..floor(x_last)), bilinear between
// vector centres; NaN where a neighbouring vector has none.
struct SpeedMap {
  cv::Point origin;  // image pixel of speed(0, 0)
  cv::Mat speed;     // CV_32F, mm/s
};
SpeedMap interpolate_speed(const SpeedGrid& g);

}  // namespace gd::tracking
