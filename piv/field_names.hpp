#pragma once
// Dataset and column names of the PIV field files, shared by the writers (field_output) and the
// readers (field_reader), so the two cannot drift apart. Layouts: README, `piv` section.
#include <string>

namespace gd::piv::names {

// HDF5 datasets.
inline constexpr const char* kX = "x";
inline constexpr const char* kY = "y";
inline constexpr const char* kXmm = "x_mm";
inline constexpr const char* kYmm = "y_mm";
inline constexpr const char* kFrameA = "frame_a";
inline constexpr const char* kFrameB = "frame_b";
inline constexpr const char* kT = "t";
inline constexpr const char* kU = "u";
inline constexpr const char* kV = "v";
inline constexpr const char* kUmm = "u_mm_s";
inline constexpr const char* kVmm = "v_mm_s";
inline constexpr const char* kSnr = "snr";
inline constexpr const char* kPeak = "peak";
inline constexpr const char* kFlag = "flag";
inline constexpr const char* kUSigma = "u_sigma";  // 1σ uncertainty, px/frame
inline constexpr const char* kVSigma = "v_sigma";
// Derived per field and vector (piv/derived_fields.hpp): gradients in 1/s with fps, else
// 1/frame (the `units` attribute says which); speed in px/frame and mm/s.
inline constexpr const char* kVorticity = "vorticity";
inline constexpr const char* kDivergence = "divergence";
inline constexpr const char* kShearStrain = "shear_strain";
inline constexpr const char* kSpeed = "speed";
inline constexpr const char* kSpeedMm = "speed_mm_s";
// The velocity as one (…, ny, nx, 3) array (u, v, 0) for ParaView's glyphs (the XDMF sidecar's
// Vector attribute): in mm/s when the calibration has a scale and a frame rate (then as u_mm_s,
// v_mm_s, on the mm grid), else in px/frame (as u, v); its `units` attribute says which. In
// mean/ too after `--average all`.
inline constexpr const char* kVelocity = "velocity";
// `--average all` (piv/field_statistics.hpp): groups of (ny, nx) datasets. mean/ holds u, v,
// u_mm_s, v_mm_s, snr, peak, flag, u_sigma, v_sigma, the derived fields of the mean and
// `samples`; rms/ holds u, v, u_mm_s, v_mm_s. Root attribute `mean_fields`: pair fields
// averaged.
inline constexpr const char* kMeanGroup = "mean";
inline constexpr const char* kRmsGroup = "rms";
inline constexpr const char* kSamples = "samples";
inline constexpr const char* kAttrMeanFields = "mean_fields";
// HDF5 root attributes (besides the provenance ones of core/h5_file.hpp).
inline constexpr const char* kAttrSettings = "piv_settings";
inline constexpr const char* kAttrFrameSeparation = "frame_separation";
inline constexpr const char* kAttrCoordinates = "coordinates";
inline constexpr const char* kAttrLegend = "legend";

// CSV columns, in file order.
inline constexpr const char* kCsvColumns[] = {"frame", "t_s",  "x_px", "y_px",       "u_px",
                                              "v_px",  "x_mm", "y_mm", "u_mm_s",     "v_mm_s",
                                              "snr",   "peak", "flag", "u_sigma_px", "v_sigma_px"};
// The uncertainty columns; files written before them lack them, the reader takes them as NaN.
inline constexpr const char* kCsvUSigma = "u_sigma_px";
inline constexpr const char* kCsvVSigma = "v_sigma_px";
// Derived columns after those: speed_px, speed_mm_s, then the gradients, whose names end in
// their unit (vorticity_1_s with fps, vorticity_1_frame without). Files written before them
// lack them.
inline constexpr const char* kCsvSpeed = "speed_px";
inline constexpr const char* kCsvSpeedMm = "speed_mm_s";
inline constexpr const char* kCsvGradients[] = {kVorticity, kDivergence, kShearStrain};
inline std::string csv_gradient_column(const char* base, bool per_second) {
  return std::string(base) + (per_second ? "_1_s" : "_1_frame");
}

}  // namespace gd::piv::names
