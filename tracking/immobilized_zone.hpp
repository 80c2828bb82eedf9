#pragma once
// The immobilized zone under a granular droplet (Metzger et al., Fig. 1b: "the bulk particle
// phase directly underneath the granular droplet appears to be largely immobile"; Figs. 2d-e,
// 3): the connected region of bulk slower than a threshold that touches the droplet's underside,
// below the chord between the leading edges and between them. The exact definition, the default
// threshold and why are in docs/zone.md.
#include <string>

#include <opencv2/core/mat.hpp>

#include "tracking/droplet_underside.hpp"
#include "tracking/zone_speed_map.hpp"

namespace gd::tracking {

struct ZoneSettings {
  // Bulk slower than this is immobile [mm/s]. Default: a quarter of the 20 mm/s the paper gives
  // as Fig. 1b's highest bulk speed (docs/zone.md, "Threshold"), validate's immobile-zone test.
  double threshold_mm_s = 5.0;
  // The zone must come within this many PIV grid spacings (dy) below the underside.
  double touch_spacings = 1.0;
  // Fields averaged (centred) into the speed each field's zone is found in; 1 = none.
  int smooth_fields = 1;
  void validate() const;  // gd::Error naming the setting (`zone.threshold_mm_s`, ...)
};

// Why a field has no (complete) zone: the number is the `flag` column of zone.csv.
enum class ZoneFlag {
  Ok = 0,
  NoDroplet = 1,  // no usable leading edges at the field's time, or the span misses the grid
  NoZone = 2,     // nothing under the droplet is slower than the threshold near its underside
  Border = 3,     // the zone reaches the PIV grid's border: area, depth, width are lower bounds
};
const char* to_string(ZoneFlag f);

struct ZoneResult {
  ZoneFlag flag = ZoneFlag::NoDroplet;
  double area_mm2 = 0.0;          // pixels of the zone × mm_per_px²
  double depth_mm = 0.0;          // largest distance of the zone's lower boundary below the chord
  double width_mm = 0.0;          // horizontal extent of the zone
  int n_vectors = 0;              // PIV vectors whose centres lie in the zone
  double mean_speed_mm_s = kNaN;  // over those vectors
  SpeedMap map;                   // the speed the zone was found in (droplet vectors replaced)
  cv::Mat mask;                   // CV_8U over map.speed, 255 in the zone
};

// The zone of one field. `grid` is the bulk speed (mm/s); `underside` the droplet at its time.
ZoneResult find_immobilized_zone(const SpeedGrid& grid, const DropletUnderside& underside,
                                 const ZoneSettings& settings, double mm_per_px);

}  // namespace gd::tracking
