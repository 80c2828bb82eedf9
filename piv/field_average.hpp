#pragma once
// Averaging of consecutive fields (paper II.A: "PIV data were then averaged over three frames,
// i.e. a period of 0.3 s, to reduce noise").
#include <span>

#include "piv/vector_field.hpp"

namespace gd::piv {

// Per vector: the mean over the fields where it is valid, flagged valid; failing that the mean
// over the fields where it was replaced, flagged replaced; masked when masked in every field;
// otherwise failed. snr and peak are averaged over the same fields. The fields must share one
// grid (gd::Error otherwise); frame_a comes from the first, frame_b from the last.
VectorField average_fields(std::span<const VectorField> fields);

}  // namespace gd::piv
