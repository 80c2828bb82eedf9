#pragma once
// File, column and key names of a `zone` output folder, shared by the writer (zone_outputs) and
// the reader (zone_reader). Layout: docs/zone.md.
namespace gd::tracking::zone_names {

inline constexpr const char* kZoneCsv = "zone.csv";
inline constexpr const char* kSummaryJson = "summary.json";
// Pictures: "zone_field<K>.png", K the field's index in the PIV file.
inline constexpr const char* kPicturePrefix = "zone_field";
inline constexpr const char* kPictureExtension = ".png";

// zone.csv columns, in file order.
inline constexpr const char* kColumns[] = {
    "field", "frame",     "t_s",       "area_mm2",   "depth_mm",   "width_mm",       "n_vectors",
    "flag",  "left_x_px", "left_y_px", "right_x_px", "right_y_px", "mean_speed_mm_s"};

// summary.json keys that readers rely on.
namespace summary {
inline constexpr const char* kThreshold = "threshold_mm_s";
inline constexpr const char* kThresholdSource = "threshold_source";
inline constexpr const char* kSettings = "settings";
inline constexpr const char* kCalibration = "calibration";
inline constexpr const char* kPivInput = "piv";
inline constexpr const char* kTrackInput = "track";
inline constexpr const char* kRepetition = "repetition";
inline constexpr const char* kFields = "n_fields";
inline constexpr const char* kFieldsWithZone = "n_fields_with_zone";
inline constexpr const char* kFlagCounts = "flag_counts";
inline constexpr const char* kMaxArea = "max_area_mm2";
inline constexpr const char* kMeanArea = "mean_area_mm2";
inline constexpr const char* kPictures = "pictures";
inline constexpr const char* kGridSpacing = "grid_spacing_mm";
// Fields whose underside followed the droplet mask of a nearby frame (the rest: the chord).
inline constexpr const char* kFieldsUndersideFromMask = "n_fields_underside_from_mask";
}  // namespace summary

}  // namespace gd::tracking::zone_names
