#pragma once
// Both sides on common axes and every metric between them (docs/validate.md, Metrics).
#include <vector>

#include "validate/alignment.hpp"
#include "validate/comparison_types.hpp"
#include "validate/side.hpp"
#include "validate/tolerances.hpp"

namespace gd::validate {

// gd::Error when the sides share no time after alignment.
Comparison compare_sides(const Side& simulation, const Side& experiment, const AlignSettings& align,
                         const Tolerances& tol);

// The per-side part (also used by --paper, with one side).
SideCurves side_curves(const Side& side, const AlignSettings& align);

}  // namespace gd::validate
