#pragma once
// Reader for a `track` output folder (edges.csv, summary.json, masks.h5), through the names the
// writers use (tracking/track_names.hpp). A folder that lacks one of the three, or holds a
// truncated one, is a gd::Error naming the file.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "core/calibration.hpp"
#include "tracking/track_report.hpp"
#include "tracking/track_types.hpp"

namespace gd::tracking {

// One repetition as the files hold it: the per-frame rows of edges.csv, and from summary.json
// the repetition's origin, fit, velocities and splits.
struct TrackRepetitionData {
  std::string input;
  std::string footage;               // fingerprint JSON; "" for folders written before fingerprints
  std::vector<FrameRecord> records;  // px as written; y_h_px, area in px from the calibration
  std::vector<double> y_h_mm, area_mm2;
  std::vector<double> band_mm, band_diameters;  // the band per frame (NaN: no two lobes)
  double band_below_time_s = kNaN;              // first time below the band criterion (10 d)
  double detachment_time_s = kNaN;              // the first split
  double band_min_mm = kNaN;                    // thinnest band before the first split
  cv::Point2d origin_px{kNaN, kNaN}, centroid0_px{kNaN, kNaN};
  cv::Size frame_size;
  std::string stop_reason;
  bool no_split = false;
  FitResult fit;
  Velocities velocities;
  std::vector<SplitEvent> splits;
};

struct TrackOutput {
  std::filesystem::path folder;
  Calibration calibration;
  nlohmann::json summary;  // the whole document
  std::vector<TrackRepetitionData> repetitions;
  FitResult fit;  // headline: of the mean curve (several repetitions) or of the single run
  VelocitySummary velocities;
  bool no_split = false;
  std::string command_line, tool, version;
};

TrackOutput read_track_output(const std::filesystem::path& folder);

// masks.h5 of one repetition: every stride-th frame's droplet mask, subsampled (CV_8U, 0/255).
struct MaskFrames {
  std::vector<long> frame;
  std::vector<cv::Mat> masks;
  int subsample = 1, stride = 1;
};
MaskFrames read_masks(const std::filesystem::path& masks_h5, int run);

FitResult fit_from_json(const nlohmann::json& j);
}  // namespace gd::tracking
