#pragma once
// What a comparison of two sides holds (docs/validate.md, Metrics): each side's curves, the
// matched masks and PIV maps, and the metrics; filled by compare_sides (comparison.hpp) with the
// help of the mask and PIV comparisons, which read and add to it.
#include <map>
#include <string>
#include <vector>

#include "tracking/repetition_average.hpp"
#include "tracking/track_types.hpp"
#include "validate/alignment.hpp"
#include "validate/metric.hpp"
#include "validate/piv_snapshot.hpp"
#include "validate/side.hpp"
#include "validate/tolerances.hpp"

namespace gd::validate {

// One side resampled: the repetitions' mean ± std at the common times and on its y_h grid.
struct SideCurves {
  std::vector<AlignedRep> reps;
  std::vector<double> lx, ly, rx, ry;  // mean edges at the common times [mm]
  std::vector<double> lx_sd, ly_sd, rx_sd, ry_sd;
  tracking::AlphaCurve alpha;  // mean ± std of α(y_h) over the repetitions
  tracking::FitResult fit;     // α(y_h) fit of the side
  double v_vert = 0, v_hor = 0, v_vert_sd = 0, v_hor_sd = 0;
  bool velocities_valid = false;
  double splits_per_rep = 0;        // within the common time range
  std::vector<double> split_times;  // mean k-th split time over the repetitions
  double t_begin = 0, t_end = 0;    // where every repetition has frames
};

struct MaskMatch {
  double t = 0;  // aligned time
  double iou = 0;
  long sim_frame = 0, exp_frame = 0;  // of the first repetition of each side
};

// The spread of each metric between repetitions within each side (validate/null_spread.hpp).
struct NullSpread {
  struct Entry {
    double rms = 0.0;  // RMS over the pairs of the metric's null value (1 − IoU for mask_iou)
    int pairs = 0;
  };
  std::map<std::string, Entry> metrics;  // by metric id; absent: no pair gave a value
  int pairs = 0;                         // pairs of repetitions compared
  int dof = 0;  // degrees of freedom of the spread: repetitions less one, summed over the sides
};

struct Comparison {
  std::vector<double> t;  // common times
  SideCurves sim, exp;
  std::vector<double> alpha_y;  // common y_h grid
  std::vector<double> alpha_sim, alpha_exp;
  std::vector<MaskMatch> masks;
  // PIV near the droplet at the first matched time (for the report's maps).
  PivSnapshot piv_sim, piv_exp;
  VortexPair vortices_sim, vortices_exp;
  std::vector<Metric> metrics;
  NullSpread null;  // the spread between repetitions within each side (judge_against_null)
};

}  // namespace gd::validate
