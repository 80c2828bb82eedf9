#pragma once
// One side of a validation ("simulation" or "experiment"): its repetitions, each one video of a
// `track` output folder with, optionally, the PIV fields of the same footage. A side is given
// as output folders (read through the track and piv readers) or as footage, which is analysed
// here with the same tracker and PIV settings for both sides (run_track_job, run_piv_job).
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "piv/field_reader.hpp"
#include "piv/multipass.hpp"
#include "tracking/settings.hpp"
#include "tracking/track_reader.hpp"

namespace gd::validate {

struct Repetition {
  std::string label;                                   // "experiment 2"
  std::shared_ptr<const tracking::TrackOutput> track;  // the folder (may hold several repetitions)
  int repetition = 0;                                  // which of its repetitions
  std::shared_ptr<const piv::FieldSeries> piv;         // null: no PIV for this repetition
  std::filesystem::path piv_file;
  std::string footage;  // the analysed footage, when known (for the frames of the report)
  bool analysed_here = false;
  const tracking::TrackRepetitionData& data() const {
    return track->repetitions[static_cast<std::size_t>(repetition)];
  }
};

struct Side {
  std::string name;  // "simulation" / "experiment"
  std::vector<Repetition> reps;
};

// What the footage of both sides is analysed with.
struct AnalysisSettings {
  tracking::TrackerSettings tracker;
  piv::PivSettings piv;
  long piv_stride = 5;  // the paper: every 5th frame at 50 Hz, phase-locked with 10 Hz ...
  int piv_average = 3;  // ... averaged over three fields (0.3 s)
  bool run_piv = true;
};

struct SideSpec {
  std::string name;
  // Each: a track output folder (summary.json inside; field.h5 beside it is its PIV), a case
  // folder (track/ and optionally piv/field.h5 or field.h5 inside), or footage.
  std::vector<std::string> inputs;
  std::optional<Calibration> calibration;  // required for footage
  std::vector<std::string> piv_files;      // explicit PIV files, one per input (optional)
};

// Footage is analysed into `work_dir`/<name>/rep<i>/{track/, field.h5}. gd::Error naming the
// input on a missing or half-written output or a missing calibration.
Side load_side(const SideSpec& spec, const AnalysisSettings& settings,
               const std::filesystem::path& work_dir, bool quiet);

}  // namespace gd::validate
