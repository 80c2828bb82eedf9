#pragma once
// The droplet's underside at a PIV field's time, from the tracked leading edges (docs/zone.md):
// the chord between the left and right leading edge (SM S1), which are the lowest droplet
// pixels near the droplet's sides. "Under the droplet" is below that chord and between the
// edges; a cap-shaped droplet's underside lies above the chord, so nothing of the droplet does.
#include <vector>

#include <opencv2/core/types.hpp>

#include "tracking/track_types.hpp"

namespace gd::tracking {

struct DropletUnderside {
  cv::Point2d left{kNaN, kNaN}, right{kNaN, kNaN};  // image px (y down)
  bool valid() const;
  // y of the chord at column x [px] (linear between the edges).
  double y_at(double x) const;
};

// The edges at time t [s]: linear between the usable records (edge_flag 0, both edges) that
// bracket t when they are at most `max_gap_frames` frame intervals apart; the nearest usable
// record when t lies within half a frame interval outside the tracked range; otherwise invalid.
DropletUnderside underside_at(const std::vector<FrameRecord>& records, double t_s,
                              double frame_dt_s, double max_gap_frames = 3.0);

}  // namespace gd::tracking
