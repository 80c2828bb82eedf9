#pragma once
// The XDMF sidecar of a PIV HDF5 file (field.xdmf beside field.h5), so ParaView's Xdmf3 reader
// opens the fields directly (docs/piv.md, "ParaView"): a temporal collection of 2-D rectilinear
// grids, one per field, each attribute a hyperslab of its (nt, ny, nx) dataset, and, after
// `--average all`, a grid "mean" with the mean/ and rms/ datasets. The grid is in mm when the
// calibration has a scale (x_mm, y_mm), else in px (y down: ParaView shows it upside down).
#include <filesystem>
#include <string>
#include <vector>

namespace gd {
class OutputSet;
}

namespace gd::piv {

struct XdmfFieldFile {
  std::string h5_name;  // as the sidecar names it (the file name: same folder)
  int nx = 0, ny = 0;
  std::vector<double> times;  // per field: t [s], or the field's index without fps
  bool calibrated = false;    // geometry from x_mm, y_mm
  bool moments = false;       // mean/ and rms/ groups present
};

// The sidecar's path for an HDF5 output: same folder and stem, extension .xdmf.
std::filesystem::path xdmf_path_for(const std::filesystem::path& h5);
// The datasets each field grid shows (per-field ones), and those of the mean grid.
const std::vector<std::string>& xdmf_field_datasets();
const std::vector<std::string>& xdmf_mean_datasets();
void write_field_xdmf(const std::filesystem::path& path, const XdmfFieldFile& file,
                      OutputSet* outputs = nullptr);
// Reads back what write_field_xdmf wrote (not XDMF in general): the HDF5 file it names, the
// grid, the times, the geometry's kind and whether the mean grid is there; `datasets` (when
// given) receives every dataset path it names, each once, in file order. gd::Error naming the
// file when it is not such a sidecar.
XdmfFieldFile read_field_xdmf(const std::filesystem::path& path,
                              std::vector<std::string>* datasets = nullptr);

}  // namespace gd::piv
