#pragma once
// Readers for the files FieldH5Output and FieldCsvOutput write (README, `piv` section), so
// `validate` and scripts read what `piv` wrote through the same names (piv/field_names.hpp).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration.hpp"
#include "piv/derived_fields.hpp"
#include "piv/field_statistics.hpp"
#include "piv/vector_field.hpp"

namespace gd::piv {

struct FieldSeries {
  std::vector<VectorField> fields;  // in file order, each with the file's calibration
  std::vector<double> t_s;          // time of each field [s] (NaN without fps)
  // Per field, as stored (empty when the file predates the derived fields).
  std::vector<DerivedFields> derived;
  std::optional<FieldMoments> moments;  // `--average all` (HDF5 only)
  Calibration calibration;
  nlohmann::json settings;  // piv_settings (HDF5 only; null from CSV)
  std::string tool, version, command_line;
  std::string footage;  // its footage's fingerprint (core/footage_fingerprint.hpp); "" before them
};

// HDF5 (.h5/.hdf5). gd::Error naming the file and the dataset when one is missing or its size
// does not match the grid (a truncated file).
FieldSeries read_field_h5(const std::filesystem::path& path);
// CSV: rows grouped into fields by `frame`; the calibration is read from the `# calibration:`
// line (6 decimals) and frame_b is not stored, so it is frame_a + the nominal separation 1.
FieldSeries read_field_csv(const std::filesystem::path& path);
// MATLAB v5 or v7.3 (.mat) as FieldMatOutput writes it (piv/mat_output.hpp), through matio:
// fields, flags and times (frame_a is the field index: the file holds no frame numbers); the
// settings and provenance are not in it. gd::Error naming the file and the variable when one is
// missing or does not match the grid, or when it is not a MAT-file.
FieldSeries read_field_mat(const std::filesystem::path& path);
// By extension.
FieldSeries read_field(const std::filesystem::path& path);

}  // namespace gd::piv
