#pragma once
// Image calibration: the one place where image pixels become millimetres and frames become
// seconds (docs/architecture.md, Conventions: image coordinates top-left/y down, bed coordinates y
// up).
#include <array>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core/types.hpp>

namespace gd {

class OutputSet;

struct Calibration {
  double mm_per_px = 0.0;           // 0: unknown, calibrated columns come out NaN
  double fps = 0.0;                 // 0: unknown, times come out NaN
  cv::Point2d origin_px{0.0, 0.0};  // image pixel that becomes (0, 0) mm
  bool y_up = false;                // true: calibrated y grows upwards (bed convention)
  // A general linear map from pixels to world millimetres (MATPIV's worldco.mat: other scales
  // in x and y, a rotation), used instead of scale, origin and y direction when set:
  // (x_mm, y_mm) = (a0 + a1 x + a2 y, b0 + b1 x + b2 y) for our 0-based pixel centres, stored
  // {a0, a1, a2, b0, b1, b2}. mm_per_px is then sqrt|a1 b2 − a2 b1| (lengths). Only piv takes it
  // (require_similarity says so elsewhere).
  std::optional<std::array<double, 6>> world_map;

  bool has_scale() const { return mm_per_px > 0.0; }
  bool has_fps() const { return fps > 0.0; }

  cv::Point2d to_mm(cv::Point2d px) const;  // position
  cv::Point2d velocity_mm_s(cv::Point2d px_per_frame) const;
  double length_mm(double px) const;  // a distance, sign-free
  double time_s(long frame) const;

  nlohmann::json to_json() const;
  std::string summary() const;  // one line, for CSV headers and logs

  // Reads `mm_per_px`, `fps`, `origin_px = [x, y]`, `y_direction = "down"|"up"` from a TOML
  // file (top level or a [calibration] table). Unknown keys are errors naming the key.
  static Calibration from_toml(const std::string& path);
  // Reads what to_json() writes (outputs carry it); errors name `where`.
  static Calibration from_json(const nlohmann::json& j, const std::string& where);
  void validate(const std::string& where) const;
  // Throws naming `where` when the calibration is a world map: the tools that measure lengths
  // and directions in the image (track, zone, validate) need a scale, an origin and a direction.
  void require_similarity(const std::string& where) const;
  // MATPIV's worldco.mat (`comap`, 3×2: xw = c11 + c21 x + c31 y, yw = c12 + c22 x + c32 y for
  // 1-based pixels) in world units of `mm_per_unit` mm (10 for cm).
  static Calibration from_matpiv_worldco(const std::string& path, double mm_per_unit);
};

// The calibration sidecar of footage: `clip.avi` → `clip.avi.calibration.toml`, a frame folder
// `frames/` → `frames.calibration.toml`, in the TOML of Calibration::from_toml. `sim render`
// writes one beside every clip (the camera knows its scale), and every tool reads it when no
// calibration is given, so simulated footage needs no --scale retyped for each tool.
std::string calibration_sidecar(const std::string& footage);
// Writes `c` as the sidecar `path` (atomic; in `outputs` when given).
void write_calibration_sidecar(const std::string& path, const Calibration& c,
                               OutputSet* outputs = nullptr);

}  // namespace gd
