#pragma once
// The result of one `track` command: one or several repetitions of an experiment. With several,
// their α(y_h) curves are averaged on a common y_h grid and the mean curve is fitted (Fig. 6a);
// the velocities are averaged over the repetitions with their standard deviation (Fig. 7).
#include <vector>

#include "tracking/repetition_average.hpp"
#include "tracking/tracker.hpp"

namespace gd::tracking {

struct VelocitySummary {
  bool valid = false;
  std::string status;
  double v_vert_mm_s = kNaN, v_hor_mm_s = kNaN, alpha_velocity_deg = kNaN;
  // Over repetitions: the sample standard deviation (n > 1) or the fit's standard error (n = 1).
  double v_vert_sd = kNaN, v_hor_sd = kNaN, alpha_velocity_sd = kNaN;
  int repetitions = 0;
};

struct TrackReport {
  std::vector<RepetitionResult> repetitions;
  AlphaCurve mean;  // several repetitions only
  FitResult fit;    // of the mean curve, or of the single run
  VelocitySummary velocities;
  bool no_split = false;  // no run split
};

// Analyses each repetition (analyse_repetition) and combines them.
TrackReport make_report(std::vector<RepetitionResult> repetitions, const TrackerSettings& settings,
                        const Calibration& calibration);

}  // namespace gd::tracking
