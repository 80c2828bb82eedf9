#pragma once
// The droplet's underside at a PIV field's time (docs/zone.md), between the left and right
// leading edge (SM S1), the lowest droplet pixels near the droplet's sides: where the tracker's
// droplet mask of a nearby frame is at hand, the lowest droplet pixel of each column, so a
// concave cap's underside is followed; elsewhere (no mask, a column without droplet) the chord
// between the edges. "Under the droplet" is below that line and between the edges.
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "tracking/track_types.hpp"

namespace gd::tracking {

struct DropletUnderside {
  cv::Point2d left{kNaN, kNaN}, right{kNaN, kNaN};  // image px (y down)
  // How far the droplet's lowest pixel lies above the chord [px], at evenly spaced fractions
  // w = k / (n − 1) of the way from the left to the right edge; NaN where that column holds no
  // droplet; empty: no mask, the chord everywhere.
  std::vector<double> rise;
  bool valid() const;
  // y of the underside at column x [px]: the chord less the mask's rise there.
  double y_at(double x) const;
  // y of the chord at column x [px] (linear between the edges).
  double chord_at(double x) const;
  bool follows_mask() const { return !rise.empty(); }
};

// Sets u.rise from a droplet mask (CV_8U, non-zero = droplet, subsampled `subsample` times) of a
// nearby frame whose own leading edges were mask_left, mask_right: the mask's underside is
// measured against its own chord and carried over to u's by the fraction of the way between the
// edges, so a droplet that sank, drifted or spread between the mask's frame and u's time keeps
// its shape on u's edges. The lowest droplet row r of a mask column stands for full-resolution
// rows r·s .. r·s + s − 1; the last of them is taken (the droplet's bottom).
void follow_mask(DropletUnderside& u, const cv::Mat& mask, int subsample, cv::Point2d mask_left,
                 cv::Point2d mask_right);

// The edges at time t [s]: linear between the usable records (edge_flag 0, both edges) that
// bracket t when they are at most `max_gap_frames` frame intervals apart; the nearest usable
// record when t lies within half a frame interval outside the tracked range; otherwise invalid.
DropletUnderside underside_at(const std::vector<FrameRecord>& records, double t_s,
                              double frame_dt_s, double max_gap_frames = 3.0);

}  // namespace gd::tracking
