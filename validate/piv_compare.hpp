#pragma once
// Bulk PIV fields near the droplet (Fig. 1b): both sides sampled at matched times on one grid
// in mm around the experiment's droplet, compared by the RMS velocity difference, the left and
// right vortex centres, and the peak speed on a circle around each.
#include <vector>

#include "validate/comparison_types.hpp"

namespace gd::validate {

// Fills cmp.piv_* for the report; returns the metrics piv_rms, vortex_centres, circle_speed.
std::vector<Metric> compare_piv(const Side& simulation, const Side& experiment, Comparison& cmp,
                                const Tolerances& tol);

// The PIV of one side near its droplet at aligned time t (mean over its repetitions that have
// PIV within half a field interval), on a grid of `spacing` mm. Empty when there is none.
PivSnapshot side_snapshot(const Side& side, const SideCurves& curves, double t, cv::Point2d centre,
                          double radius_mm, double spacing_mm);

// The droplet centre of a side at aligned time t: midway between its mean leading edges.
cv::Point2d droplet_centre(const SideCurves& curves, const std::vector<double>& times, double t);

}  // namespace gd::validate
