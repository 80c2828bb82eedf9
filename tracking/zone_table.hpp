#pragma once
// The per-field table of a `zone` output folder (zone.csv) with its writer and, beside it, the
// reader of the whole folder (zone.csv + summary.json), through the names in zone_names.hpp.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration.hpp"
#include "core/provenance.hpp"
#include "tracking/immobilized_zone.hpp"

namespace gd::tracking {

struct ZoneRow {
  long field = 0;     // index of the field in the PIV file
  long frame = 0;     // its first source frame (frame_a, as piv's CSV `frame`)
  double t_s = kNaN;  // its time: the middle of frame_a..frame_b
  double area_mm2 = 0, depth_mm = 0, width_mm = 0;
  int n_vectors = 0;
  ZoneFlag flag = ZoneFlag::NoDroplet;
  cv::Point2d left_px{kNaN, kNaN}, right_px{kNaN, kNaN};  // the leading edges used
  double mean_speed_mm_s = kNaN;
};

// zone.csv (atomic; the provenance's calibration goes into its header).
void write_zone_csv(const std::filesystem::path& path, const std::vector<ZoneRow>& rows,
                    const Provenance& provenance);

struct ZoneOutput {
  std::filesystem::path folder;
  std::vector<ZoneRow> rows;
  nlohmann::json summary;
  double threshold_mm_s = kNaN;
  Calibration calibration;
};

// gd::Error naming the file when zone.csv or summary.json is missing, lacks a column or key, or
// is truncated.
ZoneOutput read_zone_output(const std::filesystem::path& folder);

}  // namespace gd::tracking
