#pragma once
// Quantities derived from a vector field by central differences on its grid (docs/piv.md,
// "Derived fields"): vorticity ω = ∂v/∂x − ∂u/∂y, divergence ∂u/∂x + ∂v/∂y, shear strain
// (engineering, as PIVlab's "shear rate") ∂u/∂y + ∂v/∂x, and speed |(u, v)|.
#include <vector>

#include "piv/vector_field.hpp"

namespace gd::piv {

struct DerivedFields {
  // Per vector, row-major like VectorField. The gradients are NaN where the vector itself or
  // one of its four grid neighbours (left, right, above, below) has no value, which includes
  // the grid's border.
  std::vector<double> vorticity, divergence, shear_strain;
  std::vector<double> speed;       // px/frame, NaN without a value
  std::vector<double> speed_mm_s;  // NaN without scale and fps
  bool per_second = false;         // gradients in 1/s (fps known) or 1/frame
};

// The gradients are taken in the output's axes: with the calibration's fps they are in 1/s,
// and with `--y-up` y grows upwards, which flips the sign of ω and of the shear strain (the
// image's y-down axes are left-handed).
DerivedFields derive_fields(const VectorField& f);
// "1/s" or "1/frame".
const char* gradient_units(const VectorField& f);

}  // namespace gd::piv
