#pragma once
// One `track` run from footage to an output folder, the same for every front end (the `track`
// CLI, `validate`): the repetitions are tracked one after another, streamed, then combined
// (make_report) and written (edges.csv, summary.json, alpha.png, trajectories.png, masks.h5,
// alpha_mean.csv with several repetitions, overlay videos). The folder is written as `name.partial`
// and renamed when complete, so a failure leaves nothing under its name. Errors name the
// setting (`calibration.mm_per_px`), not a command-line flag.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration.hpp"
#include "core/provenance.hpp"
#include "tracking/settings.hpp"
#include "tracking/track_report.hpp"
#include "tracking/tracker.hpp"

namespace gd::tracking {

struct TrackJob {
  std::vector<std::string> inputs;  // footage, one per repetition
  std::string output;               // folder
  TrackerSettings settings;
  Calibration calibration;         // mm_per_px required; fps 0: taken from the footage
  std::string roi_mask;            // image: non-zero pixels analysed ...
  bool roi_mask_excludes = false;  // ... or excluded
  std::string background;          // frame subtracted from every frame
  bool overlay = false;  // overlay.avi (overlay_repetition<i>.avi with several repetitions)
  TrackOptions track;
  std::string log_name = "track";  // prefix of warnings on stderr
};

struct TrackJobResult {
  TrackReport report;
  nlohmann::json summary;   // as written to summary.json (without the provenance)
  Calibration calibration;  // as used (fps resolved from the footage)
};

// Errors: gd::Error; `calibration.mm_per_px` / `calibration.fps` when they are missing.
TrackJobResult run_track_job(const TrackJob& job, Provenance provenance);

// The `where` of the errors for a missing scale or frame rate (front ends may map them onto
// their own option names).
inline constexpr const char* kSettingScale = "calibration.mm_per_px";
inline constexpr const char* kSettingFps = "calibration.fps";

}  // namespace gd::tracking
