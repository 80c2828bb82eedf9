#pragma once
// A PIV field near the droplet on a regular grid in mm from the side's spatial origin (y down),
// velocities in mm/s (image axes, v > 0 downwards), with the quantities Fig. 1b reports: one
// vortex each side of the droplet (extremes of the vorticity) and the peak bulk speed on a
// circle around each vortex centre.
#include <vector>

#include <opencv2/core/types.hpp>

#include "piv/field_reader.hpp"

namespace gd::validate {

struct PivSnapshot {
  std::vector<double> x, y;  // grid [mm], nx and ny values
  std::vector<double> u, v;  // ny × nx, row-major [mm/s]; NaN where no valid vector
  cv::Point2d centre;        // the droplet's centre the region is around [mm]
  double time_s = 0;         // aligned time
  bool empty() const { return x.empty() || y.empty(); }
  double speed(double xq, double yq) const;  // bilinear, NaN outside / at gaps
  double u_at(double xq, double yq) const;
  double v_at(double xq, double yq) const;
};

// Samples field k of `series` (image px of footage whose spatial origin is `origin_px`, at
// `mm_per_px`) on a grid of `spacing_mm` within `radius_mm` of `centre` (a square).
PivSnapshot sample_field(const piv::FieldSeries& series, std::size_t k, cv::Point2d origin_px,
                         cv::Point2d centre_mm, double radius_mm, double spacing_mm);

// The grid spacing of a series in mm.
double field_spacing_mm(const piv::FieldSeries& series);

// Averages snapshots on the same grid (NaN where any is NaN).
PivSnapshot average(const std::vector<PivSnapshot>& s);

struct VortexPair {
  bool found = false;
  cv::Point2d left, right;                 // vortex centres [mm]
  double w_left = 0, w_right = 0;          // vorticity there [1/s] (image axes)
  double speed_left = 0, speed_right = 0;  // peak speed on the circle around each [mm/s]
  double rms_speed = 0;                    // over the snapshot
  double below_speed = 0;                  // mean speed in the zone just below the droplet centre
};

// Left / right: the strongest vorticity left and right of the droplet centre.
VortexPair find_vortices(const PivSnapshot& s, double circle_radius_mm);

}  // namespace gd::validate
