#pragma once
// Averaging repetitions of an experiment (Metzger et al., Fig. 6a: "average splitting angle
// ... standard deviation based on three repetitions"): each repetition's α(y_h) is binned on a
// common y_h grid; the grid covers only the range every run reaches; per bin the mean and sample
// standard deviation over the repetitions.
#include <vector>

namespace gd::tracking {

struct AlphaSeries {
  std::vector<double> y_mm, alpha_deg;
};

struct AlphaCurve {
  std::vector<double> y_mm, mean_deg, std_deg;
  std::vector<int>
      repetitions;  // repetitions contributing to each bin (all of them on the common grid)
};

AlphaCurve average_on_grid(const std::vector<AlphaSeries>& repetitions, double step_mm);

}  // namespace gd::tracking
