#pragma once
// Every setting of the tracker, with the defaults of the paper's experiments (Metzger et al.,
// II.A, TABLE I: white droplet particles 1.1 mm, black bulk particles 1.7 mm with 10 % white
// tracers, 50 Hz camera; SM S1: 5 px slices). Lengths are in mm or particle diameters so that
// they carry over to any calibration; `pixels()` turns them into px for one calibration.
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>
#include "core/leading_edges.hpp"
#include "core/table_one.hpp"

namespace gd::tracking {

// How the particles are lit, which decides what a light particle looks like.
//  front: white particles on the black bulk, lit from the camera side (the paper's set-up);
//  back:  transparent particles seen against a light background (back light): their bright
//         core is ringed by a dark refraction rim.
enum class Lighting { Front, Back };
const char* to_string(Lighting l);
Lighting lighting_from_string(const std::string& s);  // throws gd::Error

// A threshold that is either Otsu's (computed on the first frame of each repetition and then kept,
// so the segmentation does not flicker) or a fixed value.
struct Threshold {
  bool otsu = true;
  double value = 0.0;
  static Threshold parse(const std::string& text, const std::string& option);  // "otsu" | number
  std::string describe() const;
};

struct SegmentationSettings {
  double droplet_particle_mm = 1e3 * table_one::kExperimentDroplet.diameter_m;
  double bulk_particle_mm =
      1e3 * table_one::kExperimentBulk
                .diameter_m;  // the tracers are white bulk particles: this is their size
  // Side of the box filter that turns white pixels into a local white fraction, in bulk
  // particle diameters: large enough that a few tracers never fill it, small enough to keep
  // the droplet's outline.
  double window_diameters = 3.0;
  std::optional<double> window_mm;  // the same in mm, when given (overrides the diameters)
  Threshold white;                  // intensity above which a pixel is white (counts)
  Threshold fraction;               // local white fraction above which a pixel is droplet
  // Otsu's fraction threshold is kept within these bounds: a droplet is a region where at
  // least a quarter of the area is white, and never needs more than three quarters.
  double fraction_min = 0.25, fraction_max = 0.75;
  // Opening/closing disc, in bulk particle diameters: the opening takes off what a tracer or two
  // touching the droplet add to its outline, which the leading edges would otherwise follow.
  double morphology_diameters = 2.0;
  // Components below this are not droplet (tracer clusters).
  double min_area_mm2 = LeadingEdgeDefaults::kMinAreaMm2;
  bool remove_tracers = true;  // erase isolated light particles before the box filter
  Lighting lighting = Lighting::Front;
};

struct EdgeSettings {
  // SM S1, core/leading_edges.hpp: slice width, whether slices start at the outermost droplet
  // column (else a fixed grid), edges taken this many slices inward from the outermost.
  int slice_px = LeadingEdgeDefaults::kSlicePx;
  bool anchored_slices = LeadingEdgeDefaults::kAnchored;
  int inset_slices = LeadingEdgeDefaults::kInsetSlices;
  double max_jump_mm = 5.0;  // an edge moving farther than this in one frame is not trusted
};

// Bands and splits at particle resolution (tracking/droplet_bodies.hpp), in droplet-particle
// diameters d.
struct BandSettings {
  double join_diameters = 1.0;  // parts joined by a band at least this wide are one body
  double lobe_min_diameters = 4.0;
  double lobe_persistence_diameters = 1.0;
  double criterion_diameters = 10.0;  // Fig. 3: below ~10 d the immobilized zone vanishes
  bool close_sparse_texture = true;   // close a sparse droplet's holes (droplet_bodies.hpp)
};

enum class OriginMode { BottomCentre, Centre };
const char* to_string(OriginMode m);
OriginMode origin_from_string(const std::string& s);

struct FitSettings {
  int min_points = 10;
  // y_h range to fit [mm]; unset = from the start to the first second-generation split (the
  // daughters' own split changes which edges are outermost) or the end of the repetition.
  std::optional<double> y_min_mm, y_max_mm;
  // The data must span this many decay lengths (k2·Δy_h) for α_asym to be measured rather
  // than extrapolated; below it the fit is reported as not converged.
  double min_decay_lengths = 1.5;
  int max_iterations = 400;
  bool require_split = true;  // no split: α is not a splitting angle, no fit
  double grid_step_mm = 1.0;  // common y_h grid for averaging repetitions
};

struct TrackerSettings {
  SegmentationSettings segmentation;
  EdgeSettings edges;
  OriginMode origin = OriginMode::BottomCentre;
  BandSettings band;
  int split_persist_frames = 3;  // a split counts once the pieces stay apart this long
  // A split whose daughters join again within this many frames of it is undone (a sparse band
  // hides and shows its last chain; tracking/fragment_tracker.hpp). 0: never undone.
  int split_rejoin_frames = 15;
  // Which droplet of the first frame to track when it holds several: 0 = none (an error
  // naming the frame and the count), k ≥ 1 = the k-th from the left, -1 = the largest.
  int first_droplet = 0;
  int min_velocity_frames = 5;
  FitSettings fit;
  int mask_stride = 5;     // masks.h5 keeps every n-th frame's mask ...
  int mask_subsample = 2;  // ... subsampled n× in each direction

  void validate() const;  // throws gd::Error naming the setting
  nlohmann::json to_json() const;
};

// The settings in pixels for one calibration.
struct PixelSettings {
  double bulk_px, droplet_px;
  int window_px;      // odd
  int morphology_px;  // odd, ≥ 1
  double min_area_px;
  double max_jump_px;
};
PixelSettings pixels(const TrackerSettings& s, double mm_per_px);

}  // namespace gd::tracking
