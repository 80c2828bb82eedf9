#pragma once
// Dataset and column names of the PIV field files, shared by the writers (field_output) and the
// readers (field_reader), so the two cannot drift apart. Layouts: README, `piv` section.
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

}  // namespace gd::piv::names
