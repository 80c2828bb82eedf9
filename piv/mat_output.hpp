#pragma once
// `-o field.mat`: the fields as a MATLAB v7.3 MAT-file (docs/piv.md, "MATLAB"), which is HDF5
// behind a 512-byte user block whose text starts "MATLAB 7.3 MAT-file". Variables as MATPIV
// saves them: x, y (ny×nx, meshgrid) [px], u, v (ny×nx×nt) [px/frame], snr, pkh (peak height),
// and ours: flag (ny×nx×nt) and t (1×nt) [s]; each a double dataset with the attribute MATLAB_class
// = "double". MATLAB arrays are column-major and HDF5's are row-major, so an ny×nx×nt array is
// stored with HDF5 dims (nt, nx, ny), as MATLAB itself writes it. Fields are appended one at a
// time; atomic. read_field_mat (piv/field_reader.hpp) reads it back.
#include <filesystem>
#include <memory>

#include "core/provenance.hpp"
#include "piv/field_statistics.hpp"
#include "piv/vector_field.hpp"

namespace gd::piv {

// Variable names (the MAT-file's datasets) and the user block's layout, for writer and tests.
namespace mat {
inline constexpr const char* kX = "x";
inline constexpr const char* kY = "y";
inline constexpr const char* kU = "u";
inline constexpr const char* kV = "v";
inline constexpr const char* kSnr = "snr";
inline constexpr const char* kPeak = "pkh";
inline constexpr const char* kFlag = "flag";  // as piv/vector_field.hpp's VectorFlag, in double
inline constexpr const char* kT = "t";        // 1×nt [s], NaN without fps
// `--average all` (piv/field_statistics.hpp), ny×nx each.
inline constexpr const char* kUMean = "u_mean";
inline constexpr const char* kVMean = "v_mean";
inline constexpr const char* kURms = "u_rms";
inline constexpr const char* kVRms = "v_rms";
inline constexpr const char* kClassAttr = "MATLAB_class";
inline constexpr const char* kHeaderStart = "MATLAB 7.3 MAT-file";
inline constexpr int kUserBlock = 512;
}  // namespace mat

class FieldMatOutput {
 public:
  FieldMatOutput(const std::filesystem::path& path, const Provenance& provenance,
                 const VectorField& first);
  ~FieldMatOutput();
  void append(const VectorField& f);
  // u_mean, v_mean, u_rms, v_rms, once, before commit().
  void write_moments(const FieldMoments& moments);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The 128 header bytes of the user block: text padded with spaces to 116 bytes, 8 bytes of
// subsystem offset (zero), version 0x0200 and the endian indicator "IM" (little-endian).
std::string mat73_header(const std::string& created);

}  // namespace gd::piv
