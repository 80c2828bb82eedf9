#pragma once
// Mean and RMS fields over a whole sequence (`--average all`; docs/piv.md, "Averages"),
// accumulated one field at a time (Welford's update), so a video's fields are never all held.
#include <cstdint>
#include <vector>

#include "piv/vector_field.hpp"

namespace gd::piv {

struct FieldMoments {
  // Per vector the mean over the fields where it has a value (valid or replaced), flagged valid
  // when at least one of them was valid, replaced when all were replaced, masked when it was
  // masked in every field and failed otherwise. snr and peak are averaged alike, u_sigma and
  // v_sigma are the σ of the mean of independent fields, sqrt(Σσ²)/n. frame_a is the first
  // field's, frame_b the last's; `averaged` counts the pair fields.
  VectorField mean;
  // Fluctuation RMS, sqrt(mean((u − ū)²)) over the same fields (the population form: a field
  // of one sample has RMS 0); NaN where there is no value.
  std::vector<double> u_rms, v_rms;
  std::vector<std::int32_t> samples;  // fields that entered each vector's mean
};

class FieldStatistics {
 public:
  // The first field sets the grid; a later one on another grid is a gd::Error.
  void add(const VectorField& f);
  long fields() const { return fields_; }
  // gd::Error when no field was added.
  FieldMoments result() const;

 private:
  struct Cell {
    double mu = 0, mv = 0, qu = 0, qv = 0, snr = 0, peak = 0, su2 = 0, sv2 = 0;
    std::int32_t n = 0, n_valid = 0, n_masked = 0, n_snr = 0, n_peak = 0;
  };
  VectorField first_;
  long last_frame_b_ = 0;
  int averaged_ = 0;
  std::vector<Cell> cells_;
  long fields_ = 0;
};

}  // namespace gd::piv
