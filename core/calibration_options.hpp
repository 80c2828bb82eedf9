#pragma once
// The calibration flags of the CLIs (CLI11), resolved into a Calibration (calibration.hpp).
#include <optional>
#include <string>

#include "core/calibration.hpp"

namespace CLI {
class App;
}

namespace gd {

// The calibration flags every CLI shares: --scale, --fps, --origin-px, --y-up, --calibration FILE.
// Flags given on the command line override the file's values; without a file, the sidecar of
// `footage` (when there is one) stands in for it. With `world_maps` (piv), --calibration also
// takes MATPIV's worldco.mat, with --world-units saying what its world coordinates are in.
class CalibrationOptions {
 public:
  void add_to(CLI::App& app, bool world_maps = false);
  Calibration resolve(const std::string& footage = "") const;

 private:
  std::optional<double> scale_;
  std::optional<double> fps_;
  std::optional<std::string> origin_;
  bool y_up_ = false;
  std::string file_;
  std::string world_units_;
  bool world_maps_ = false;
};

}  // namespace gd
