#pragma once
// Writers for a stream of vector fields, one field appended at a time (a video's fields are
// never all held). Layouts are documented in the README's `piv` section.
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/provenance.hpp"
#include "piv/field_statistics.hpp"
#include "piv/vector_field.hpp"

namespace gd::piv {

// HDF5: /x (nx) and /y (ny) [px], /x_mm, /y_mm [mm]; per field /frame_a, /frame_b, /t [s];
// per field and vector (nt, ny, nx): /u, /v [px/frame], /u_mm_s, /v_mm_s [mm/s], /snr, /peak,
// /flag (uint8), /u_sigma, /v_sigma, and the derived /vorticity, /divergence, /shear_strain,
// /speed, /speed_mm_s (piv/derived_fields.hpp). Root attributes: provenance, piv_settings
// (JSON), frame_separation. write_moments adds the mean/ and rms/ groups (piv/field_names.hpp).
class FieldH5Output {
 public:
  FieldH5Output(const std::filesystem::path& path, const Provenance& provenance,
                const VectorField& first, const nlohmann::json& settings);
  ~FieldH5Output();
  void append(const VectorField& f);
  // The `--average all` statistics, once, before commit().
  void write_moments(const FieldMoments& moments);
  void commit();
  long fields() const { return fields_; }
  bool has_moments() const { return has_moments_; }
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long fields_ = 0;
  bool has_moments_ = false;
};

// CSV: one row per vector and field: frame, t_s, x_px, y_px, u_px, v_px, x_mm, y_mm, u_mm_s,
// v_mm_s, snr, peak, flag, u_sigma_px, v_sigma_px, speed_px, speed_mm_s, vorticity_1_s,
// divergence_1_s, shear_strain_1_s (u_px, v_px in px per frame; the gradients' names end in
// _1_frame without fps).
class FieldCsvOutput {
 public:
  FieldCsvOutput(const std::filesystem::path& path, const Provenance& provenance);
  ~FieldCsvOutput();
  void append(const VectorField& f);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gd::piv
