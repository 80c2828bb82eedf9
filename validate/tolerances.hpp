#pragma once
// The tolerance of every metric (docs/validate.md says what each compares). Defaults are
// compiled in and shipped as validate/default_tolerances.toml; a TOML file overrides any of them
// (top level or a [tolerances] table). An unknown key is an error naming the file and the key,
// with the closest known name ("did you mean").
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace gd::validate {

struct Tolerances {
  double mask_iou_min = 0.7;          // mean IoU of the droplet masks at matched times
  double trajectory_rms_mm = 2.0;     // RMS distance of the leading edges
  double alpha_rms_deg = 5.0;         // RMS difference of α(y_h) over the common range
  double alpha_asym_sigma = 2.0;      // |Δα_asym| ≤ this × the combined standard error ...
  double alpha_asym_floor_deg = 1.0;  // ... or ≤ this
  double split_count = 0.0;           // |Δ number of splits| (mean over repetitions)
  double split_time_s = 0.3;          // RMS difference of matched split times
  double velocity_relative = 0.15;    // |Δv| ≤ this × |v of the experiment| ...
  double velocity_floor_mm_s = 0.5;   // ... or ≤ this
  double piv_rms_relative = 0.3;    // RMS |Δ velocity| near the droplet ≤ this × RMS speed ...
  double piv_rms_floor_mm_s = 1.0;  // ... or ≤ this
  double vortex_centre_mm = 10.0;   // distance of the left / right vortex centres
  double circle_speed_relative = 0.25;  // peak speed on the circle around each vortex
  double circle_radius_mm = 20.0;       // that circle (Fig. 1b: 20 mm)
  double piv_region_mm = 60.0;          // PIV compared within this radius of the droplet
  double paper_time_s = 0.5;            // published times (Fig. 1) are met within this
  double paper_speed_relative = 0.5;    // published speeds (Fig. 1b, ~20 mm/s) within this
  double paper_motion_mm = 5.0;         // travel below this is "no coherent motion"

  static Tolerances from_toml(const std::string& path);
  nlohmann::json to_json() const;
  // The names of all keys, in the order of the shipped file.
  static std::vector<std::string> keys();
};

}  // namespace gd::validate
