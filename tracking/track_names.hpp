#pragma once
// File, column, key and dataset names of a `track` output folder, shared by the writers
// (track_outputs, track_job) and the reader (track_reader). Layout: README, `track` section.
namespace gd::tracking::names {

inline constexpr const char* kEdgesCsv = "edges.csv";
inline constexpr const char* kSummaryJson = "summary.json";
inline constexpr const char* kMasksH5 = "masks.h5";
inline constexpr const char* kAlphaMeanCsv = "alpha_mean.csv";
inline constexpr const char* kAlphaPng = "alpha.png";
inline constexpr const char* kTrajectoriesPng = "trajectories.png";

// edges.csv columns, in file order.
inline constexpr const char* kEdgeColumns[] = {"repetition",
                                               "frame",
                                               "t_s",
                                               "left_x_px",
                                               "left_y_px",
                                               "right_x_px",
                                               "right_y_px",
                                               "left_x_mm",
                                               "left_y_mm",
                                               "right_x_mm",
                                               "right_y_mm",
                                               "y_h_mm",
                                               "alpha_deg",
                                               "n_fragments",
                                               "droplet_area_mm2",
                                               "n_tracers",
                                               "edge_flag",
                                               "band_mm",
                                               "band_droplet_diameters",
                                               "band_fragment"};
// The band columns (tracking/droplet_bodies.hpp): empty (NaN) while no fragment has two lobes.
inline constexpr const char* kBandMm = "band_mm";
inline constexpr const char* kBandDiameters = "band_droplet_diameters";
inline constexpr const char* kBandFragment = "band_fragment";
// alpha_mean.csv columns.
inline constexpr const char* kAlphaMeanColumns[] = {"y_h_mm", "alpha_mean_deg", "alpha_std_deg",
                                                    "repetitions"};

// masks.h5: per repetition a group "repetition<i>" with these datasets, and these root attributes.
inline constexpr const char* kMaskRepetitionPrefix = "repetition";
inline constexpr const char* kMaskMasks = "masks";
inline constexpr const char* kMaskFrame = "frame";
inline constexpr const char* kAttrMaskSubsample = "mask_subsample";
inline constexpr const char* kAttrMaskStride = "mask_frame_stride";

// summary.json keys that readers rely on.
namespace summary {
inline constexpr const char* kAlphaAsym = "alpha_asym_deg";
inline constexpr const char* kAlphaAsymSe = "alpha_asym_se_deg";
inline constexpr const char* kK1 = "k1_deg";
inline constexpr const char* kK1Se = "k1_se_deg";
inline constexpr const char* kK2 = "k2_per_mm";
inline constexpr const char* kK2Se = "k2_se_per_mm";
inline constexpr const char* kR2 = "r2";
inline constexpr const char* kFitRange = "fit_range_mm";
inline constexpr const char* kFitConverged = "fit_converged";
inline constexpr const char* kFitStatus = "fit_status";
inline constexpr const char* kVVert = "v_vert_mm_s";
inline constexpr const char* kVHor = "v_hor_mm_s";
inline constexpr const char* kVVertSd = "v_vert_sd_mm_s";
inline constexpr const char* kVHorSd = "v_hor_sd_mm_s";
inline constexpr const char* kAlphaVelocity = "alpha_velocity_deg";
inline constexpr const char* kVelocityStatus = "velocity_status";
inline constexpr const char* kNoSplit = "no_split";
inline constexpr const char* kSplits = "splits";
inline constexpr const char* kRepetitions = "repetitions";
inline constexpr const char* kNRepetitions = "n_repetitions";
inline constexpr const char* kCalibration = "calibration";
inline constexpr const char* kSettings = "settings";
inline constexpr const char* kInputs = "inputs";
// Per repetition (and per split).
inline constexpr const char* kOriginPx = "origin_px";
inline constexpr const char* kInitialCentroidPx = "initial_centroid_px";
inline constexpr const char* kWidthPx = "width_px";
inline constexpr const char* kHeightPx = "height_px";
inline constexpr const char* kStopReason = "stop_reason";
inline constexpr const char* kInput = "input";
inline constexpr const char* kFootage = "footage";  // core/footage_fingerprint.hpp
inline constexpr const char* kFit = "fit";
inline constexpr const char* kTimeS = "time_s";
inline constexpr const char* kFrame = "frame";
inline constexpr const char* kParent = "parent";
inline constexpr const char* kChildren = "children";
inline constexpr const char* kGeneration = "generation";
// The band (per split event, per repetition and, one value per repetition, at the top).
inline constexpr const char* kBandBelowTimeS = "band_below_criterion_time_s";
inline constexpr const char* kBandBelowFrame = "band_below_criterion_frame";
inline constexpr const char* kBandCriterion = "band_criterion_droplet_diameters";
inline constexpr const char* kDetachmentTimeS = "detachment_time_s";
inline constexpr const char* kDetachmentFrame = "detachment_frame";
inline constexpr const char* kBandMinMm = "band_min_mm";
}  // namespace summary

}  // namespace gd::tracking::names
