#pragma once
// The PIV data currency (docs/architecture.md, "Data currencies"): a regular grid of vectors with,
// per vector, the displacement rate u, v [px/frame], the correlation signal-to-noise ratio, the
// correlation peak height and a flag; plus the calibration that turns them into mm and mm/s.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/calibration.hpp"

namespace gd::piv {

// Stored as uint8 in HDF5 and as a number in CSV, so the values are part of the file format.
enum class VectorFlag : std::uint8_t {
  Valid = 0,     // measured and passed every filter
  Replaced = 1,  // rejected by a filter, value interpolated from its neighbours
  Masked = 2,    // window centre inside the mask: no measurement, u = v = NaN
  Failed = 3,    // no correlation (blank window) or rejected without a replacement: NaN
  // No particle texture in the window in either frame (a blank region: the freeboard above the
  // bed, a wall): not measured and not filled from its neighbours, u = v = NaN.
  NoSignal = 4,
};

const char* flag_name(VectorFlag f);
// "0 valid, 1 replaced, 2 masked, 3 failed" (written next to the flag dataset).
std::string flag_legend();
inline bool has_value(VectorFlag f) {
  return f == VectorFlag::Valid || f == VectorFlag::Replaced;
}

struct VectorField {
  // Vector centres in image pixels (origin top-left, x right, y down; pixel centres at
  // integer coordinates): x holds the nx column positions, y the ny row positions.
  std::vector<double> x, y;
  // Per vector, row-major (ny rows of nx): index = j * nx + i.
  std::vector<double> u, v;  // px/frame (displacement divided by frame_separation)
  std::vector<double> snr;   // correlation peak / highest value outside a 7x7 box
  std::vector<double> peak;  // height of the normalised correlation peak
  // Standard (1σ) uncertainty of u and v [px/frame] from correlation statistics (Wieneke 2015;
  // piv/correlation_uncertainty.hpp); NaN where it cannot be stated (replaced, masked, failed).
  std::vector<double> u_sigma, v_sigma;
  std::vector<VectorFlag> flag;

  Calibration calibration;
  long frame_a = 0, frame_b = 1;  // source frames of the first A and the last B
  double frame_separation = 1.0;  // source frames between A and B of each pair
  int averaged = 1;               // number of pair fields averaged into this one

  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  VectorField() = default;
  VectorField(std::vector<double> xs, std::vector<double> ys);

  int nx() const { return static_cast<int>(x.size()); }
  int ny() const { return static_cast<int>(y.size()); }
  std::size_t size() const { return x.size() * y.size(); }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * x.size() + i; }

  std::size_t count(VectorFlag f) const;
  // Time of the field [s]: the middle of the span from frame_a to frame_b (NaN without fps).
  double time_s() const;
};

}  // namespace gd::piv
