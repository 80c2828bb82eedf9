#pragma once
// A synthetic case for the immobilized zone (docs/zone.md, Tests): a PIV sequence written with
// piv's own writers (HDF5 and CSV) and a track output folder written with tracking's writers, for a
// droplet that sinks and drifts, with a still half-ellipse under it of known semi-axes, a bulk
// flowing around at 20 mm/s through a smooth transition, slow droplet vectors above its underside
// and slow vortex centres beside it.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace gd::tracking::test {

struct ZoneCaseParams {
  std::uint64_t seed = 1;
  int fields = 6;
  int stride = 5;  // source frames per field
  double mm_per_px = 0.39, fps = 50.0;
  double threshold_mm_s = 5.0;   // where the transition crosses: the still region's edge
  double noise_px = 0.0;         // σ of Gaussian noise on u and v [px/frame]
  double failed_fraction = 0.0;  // bulk vectors failed (NaN, flag 3)
  bool still_zone = true;        // false: the bulk flows right under the droplet
  bool calibrated_piv = true;    // false: the PIV file carries no calibration (px/frame only)
  bool world_map_piv = false;    // the PIV's calibration is a world map (MATPIV's worldco.mat)
  double max_tilt_deg = 0.0;     // the chord tilts by up to this, drawn per seed
  long piv_frame_offset = 0;     // first source frame of the PIV fields (0: the track's first)
  // A concave cap: the underside's middle rises this far above the chord [px] (a parabola
  // through the edges); the still region fills the hollow too (use with max_tilt_deg = 0).
  double concave_px = 0.0;
  bool write_masks = false;  // the droplet's masks in masks.h5, every 5th frame, 2× subsampled
};

struct ZoneCase {
  std::filesystem::path piv, track;
  std::filesystem::path piv_csv;  // the same fields through piv's CSV writer
  double spacing_mm = 0.0;
  // Per field: the still region's area (the half-ellipse π·a·b/2 plus the hollow of a concave
  // cap), depth (b, + concave_px: from the underside) and width 2a, in mm.
  std::vector<double> area_mm2, depth_mm, width_mm;
};

ZoneCase make_zone_case(const std::filesystem::path& dir, const ZoneCaseParams& params);

}  // namespace gd::tracking::test
