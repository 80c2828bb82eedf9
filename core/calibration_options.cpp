#include "core/calibration_options.hpp"

#include <filesystem>
#include <sstream>
#include <system_error>

#include <CLI/CLI.hpp>

#include "core/cli.hpp"
#include "core/error.hpp"

namespace gd {

namespace {

cv::Point2d parse_point(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  double x = 0, y = 0;
  char comma = 0;
  if (!(in >> x >> comma >> y) || comma != ',' || !(in >> std::ws).eof())
    throw Error::at_key("", where, "expected 'x,y', got '" + text + "'");
  return {x, y};
}

}  // namespace

void CalibrationOptions::add_to(CLI::App& app, bool world_maps) {
  world_maps_ = world_maps;
  app.add_option("--scale", scale_, "calibration: millimetres per pixel")
      ->check(positive_number())
      ->group("Calibration");
  app.add_option("--fps", fps_, "calibration: frames per second")
      ->check(positive_number())
      ->group("Calibration");
  app.add_option("--origin-px", origin_, "calibration: image pixel 'x,y' that becomes (0,0) mm")
      ->group("Calibration");
  app.add_flag("--y-up", y_up_, "calibrated y grows upwards (bed convention)")
      ->group("Calibration");
  app.add_option("--calibration", file_,
                 world_maps ? "calibration TOML file (flags override it), or MATPIV's worldco.mat "
                              "(with --world-units)"
                            : "calibration TOML file (flags override it)")
      ->check(CLI::ExistingFile)
      ->group("Calibration");
  if (world_maps)
    app.add_option("--world-units", world_units_,
                   "with --calibration worldco.mat: the unit of its world coordinates (mm, cm, m)")
        ->check(CLI::IsMember({"mm", "cm", "m"}))
        ->group("Calibration");
}

Calibration CalibrationOptions::resolve(const std::string& footage) const {
  std::string file = file_;
  std::error_code ec;
  if (file.empty() && !footage.empty() &&
      std::filesystem::is_regular_file(calibration_sidecar(footage), ec))
    file = calibration_sidecar(footage);
  const bool mat = std::filesystem::path(file).extension() == ".mat";
  if (!world_units_.empty() && !mat)
    throw UsageError("--world-units goes with --calibration worldco.mat (MATPIV's world map)");
  if (mat && !world_maps_)
    throw Error(file,
                "a MAT-file calibration (MATPIV's worldco.mat) is a world map, which only "
                "piv takes: give a calibration TOML file or --scale here");
  if (mat) {
    if (world_units_.empty())
      throw UsageError(file +
                       ": give --world-units (mm, cm or m): MATPIV's world coordinates "
                       "carry no unit");
    if (scale_ || origin_ || y_up_)
      throw UsageError(file +
                       ": a world map has its own scale, origin and directions: give no "
                       "--scale, --origin-px or --y-up with it");
    const double k = world_units_ == "mm" ? 1.0 : world_units_ == "cm" ? 10.0 : 1000.0;
    Calibration c = Calibration::from_matpiv_worldco(file, k);
    if (fps_) c.fps = *fps_;
    c.validate(file);
    return c;
  }
  Calibration c = file.empty() ? Calibration{} : Calibration::from_toml(file);
  if (scale_) c.mm_per_px = *scale_;
  if (fps_) c.fps = *fps_;
  if (origin_) c.origin_px = parse_point(*origin_, "--origin-px");
  if (y_up_) c.y_up = true;
  c.validate(file.empty() ? "calibration" : file);
  return c;
}

}  // namespace gd
