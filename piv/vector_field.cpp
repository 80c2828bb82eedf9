#include "piv/vector_field.hpp"

#include <algorithm>

namespace gd::piv {

const char* flag_name(VectorFlag f) {
  switch (f) {
    case VectorFlag::Valid:
      return "valid";
    case VectorFlag::Replaced:
      return "replaced";
    case VectorFlag::Masked:
      return "masked";
    case VectorFlag::Failed:
      return "failed";
    case VectorFlag::NoSignal:
      return "no signal";
  }
  return "unknown";
}

std::string flag_legend() {
  return "0 valid, 1 replaced (interpolated), 2 masked, 3 failed (u, v NaN), 4 no signal (no "
         "texture in the window, u, v NaN)";
}

VectorField::VectorField(std::vector<double> xs, std::vector<double> ys)
    : x(std::move(xs)), y(std::move(ys)) {
  const std::size_t n = size();
  u.assign(n, kNaN);
  v.assign(n, kNaN);
  snr.assign(n, kNaN);
  peak.assign(n, kNaN);
  u_sigma.assign(n, kNaN);
  v_sigma.assign(n, kNaN);
  flag.assign(n, VectorFlag::Failed);
}

std::size_t VectorField::count(VectorFlag f) const {
  return static_cast<std::size_t>(std::count(flag.begin(), flag.end(), f));
}

double VectorField::time_s() const {
  if (!calibration.has_fps()) return kNaN;
  return 0.5 * static_cast<double>(frame_a + frame_b) / calibration.fps;
}

}  // namespace gd::piv
