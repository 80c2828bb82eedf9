#pragma once
// A picture of one field's immobilized zone (docs/zone.md, Outputs): the bulk speed colour-coded
// (viridis over [0, vmax]), the zone outlined in white, the droplet's underside chord and
// leading edges in red, mm axes from the calibration and a colour bar marking the threshold.
#include <filesystem>
#include <string>

#include <opencv2/core/mat.hpp>

#include "core/calibration.hpp"
#include "tracking/immobilized_zone.hpp"

namespace gd::tracking {

// BGR picture, drawn with OpenCV: `shown` is the field's speed as measured (the zone's own map
// has the droplet's vectors replaced), on the same grid as the zone's mask.
cv::Mat render_zone_picture(const SpeedMap& shown, const ZoneResult& zone,
                            const DropletUnderside& underside, const Calibration& calibration,
                            double vmax, double threshold, const std::string& title);

// The same, PNG-encoded and written through a checked file (inside an output's partial).
void write_zone_picture(const std::filesystem::path& png, const cv::Mat& picture,
                        const std::string& display);

}  // namespace gd::tracking
