#pragma once
// `-o field.mat`: the fields as a MATLAB MAT-file through matio (core/mat_file.hpp; docs/piv.md,
// "MATLAB"), version 5 by default (MATLAB, Octave and scipy.io.loadmat read it) or 7.3
// (`--mat-version 7.3`, for variables over 2 GiB). Variables as MATPIV saves them: x, y (ny×nx,
// meshgrid) [px], u, v (ny×nx×nt) [px/frame], snr, pkh (peak height); and ours: flag (ny×nx×nt),
// t (1×nt) [s], the calibrated x_mm, y_mm [mm] and u_mm_s, v_mm_s [mm/s] under the names of the
// HDF5 output (NaN where the calibration lacks a scale or a frame rate), and `calibration` (its
// one-line summary). The fields are held until commit() (a v5 file is written whole); atomic.
// read_field_mat (piv/field_reader.hpp) reads it back.
#include <filesystem>
#include <memory>

#include "core/mat_file.hpp"
#include "core/provenance.hpp"
#include "piv/field_statistics.hpp"
#include "piv/vector_field.hpp"

namespace gd::piv {

// Variable names, for writer, reader and tests.
namespace mat {
inline constexpr const char* kX = "x";
inline constexpr const char* kY = "y";
inline constexpr const char* kU = "u";
inline constexpr const char* kV = "v";
inline constexpr const char* kSnr = "snr";
inline constexpr const char* kPeak = "pkh";
inline constexpr const char* kFlag = "flag";  // as piv/vector_field.hpp's VectorFlag, in double
inline constexpr const char* kT = "t";        // 1×nt [s], NaN without fps
inline constexpr const char* kXmm = "x_mm";   // ny×nx [mm]
inline constexpr const char* kYmm = "y_mm";
inline constexpr const char* kUmm = "u_mm_s";  // ny×nx×nt [mm/s]
inline constexpr const char* kVmm = "v_mm_s";
inline constexpr const char* kCalibration = "calibration";  // char: Calibration::summary()
// `--average all` (piv/field_statistics.hpp), ny×nx each.
inline constexpr const char* kUMean = "u_mean";
inline constexpr const char* kVMean = "v_mean";
inline constexpr const char* kURms = "u_rms";
inline constexpr const char* kVRms = "v_rms";
}  // namespace mat

class FieldMatOutput {
 public:
  FieldMatOutput(const std::filesystem::path& path, const Provenance& provenance,
                 const VectorField& first, MatVersion version = MatVersion::V5);
  ~FieldMatOutput();
  void append(const VectorField& f);
  // u_mean, v_mean, u_rms, v_rms, once, before commit().
  void write_moments(const FieldMoments& moments);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gd::piv
