#pragma once
// Putting the repetitions of both sides on common axes (docs/validate.md, Alignment): a time
// origin (the first frame, or the first droplet motion) and a spatial origin (the initial
// droplet's α origin, or the calibration's origin), positions in mm with y down from that
// origin, then resampling to common times and a common y_h grid.
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "validate/side.hpp"

namespace gd::validate {

// Start: each repetition's first frame; Motion: its first droplet motion; Footage: the times
// as recorded (footage that starts with the vibration on both sides).
enum class TimeOrigin { Start, Motion, Footage };
enum class SpaceOrigin { Droplet, Calibration };
TimeOrigin time_origin_from_string(const std::string& s);    // "start" | "motion" | "footage"
SpaceOrigin space_origin_from_string(const std::string& s);  // "droplet" | "calibration"
const char* to_string(TimeOrigin o);
const char* to_string(SpaceOrigin o);

struct AlignSettings {
  TimeOrigin time = TimeOrigin::Start;
  double motion_threshold_mm = 1.0;  // first motion: y_h first reaches this
  SpaceOrigin space = SpaceOrigin::Droplet;
  double dt_s = 0.0;       // common time step; 0: the coarser side's frame interval
  double y_step_mm = 1.0;  // common y_h grid step
};

// One repetition in aligned coordinates: t from the time origin [s], edges in mm from the
// spatial origin (x right, y down), NaN where the frame's edges are not usable.
struct AlignedRep {
  std::vector<double> t, lx, ly, rx, ry, y_h, alpha;
  std::vector<int> n_fragments;
  double t0 = 0.0;  // the time origin in the footage's own time [s]
  double frame_dt = 0.0;
  cv::Point2d origin_px;
  double mm_per_px = 0.0;
  std::vector<double> split_t;  // aligned split times, sorted
  std::vector<int> split_generation;
  // α(y_h) points within the repetition's fit range (the first split's), for the curves.
  std::vector<double> fit_y, fit_alpha;
  double t_begin() const { return t.empty() ? 0.0 : t.front(); }
  double t_end() const { return t.empty() ? 0.0 : t.back(); }
};

AlignedRep align(const Repetition& rep, const AlignSettings& settings);

// Linear interpolation of (x, y) at xq; NaN outside, at NaN neighbours, or across a gap wider
// than `max_gap`.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq,
                   double max_gap);

// Mean and sample standard deviation of the finite values (std NaN below two).
void mean_std(const std::vector<double>& v, double& mean, double& sd);

}  // namespace gd::validate
