#pragma once
// The tolerance of every metric (docs/validate.md says what each compares). Defaults are
// compiled in and shipped as validate/default_tolerances.toml; a TOML file overrides any of them
// (top level or a [tolerances] table). An unknown key is an error naming the file and the key,
// with the closest known name ("did you mean").
//
// The null (trust issue item 2, docs/validate.md "Tolerances from repetitions"): how far two
// single repetitions of one scenario lie apart on each metric. A metric's tolerance is the 95 %
// predictive interval of that spread, null_factor x t(dof) x null x sqrt((1/n_sim + 1/n_exp) / 2)
// with Student's t for the repetitions the null was measured on, never below the metric's floor.
// The null comes from the sides' own repetitions when a side has two or more, else from the
// shipped file's [null] table (measured on seeds of the demo preset), else the fixed tolerance
// below stands. null_factor = 0 keeps the fixed tolerances.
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
  // Floors of the null's tolerances, the methods' own resolution: averaging several folders'
  // α(y_h) on one grid moves the mean curve by ≈ 0.5°; an edge is placed to about half a droplet
  // particle.
  double alpha_rms_floor_deg = 1.0;
  double trajectory_floor_mm = 0.5;
  double null_factor = 1.0;  // scales the null's 95 % interval (see above); 0: fixed tolerances
  // Per metric id: the RMS of its compared value between two single repetitions (of 1 − IoU for
  // mask_iou), in the metric's unit. Default: the shipped file's [null] table.
  std::map<std::string, double> null_rms = shipped_null();
  // How many repetitions null_rms was measured on (its t has one degree of freedom fewer).
  double null_repetitions = shipped_null_repetitions();

  static Tolerances from_toml(const std::string& path);
  // `text` read as such a file named `source` (for messages).
  static Tolerances from_toml_text(const std::string& text, const std::string& source);
  nlohmann::json to_json() const;
  // The names of all keys, in the order of the shipped file.
  static std::vector<std::string> keys();
  // The metric ids a [null] table may name.
  static const std::vector<std::string>& null_keys();
  // The [null] table of validate/default_tolerances.toml, compiled in.
  static std::map<std::string, double> shipped_null();
  static double shipped_null_repetitions();
};

// validate/default_tolerances.toml's text, compiled in (validate/CMakeLists.txt).
extern const char* const kShippedTolerancesToml;

}  // namespace gd::validate
