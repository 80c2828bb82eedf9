#pragma once
// Droplet shape over time: the masks of both sides (masks.h5) at matched times, put on one
// grid in mm from each side's spatial origin, compared by intersection over union.
#include <vector>

#include "validate/comparison_types.hpp"

namespace gd::validate {

Metric compare_masks(const Side& simulation, const Side& experiment, const Comparison& cmp,
                     const Tolerances& tol, std::vector<MaskMatch>& matches);

}  // namespace gd::validate
