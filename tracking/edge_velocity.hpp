#pragma once
// Leading-edge velocities (Metzger et al., Fig. 7): straight-line fits of each edge's x and y
// against time over a window (by default from the first split, when the daughters have
// detached, to the end of the tracked first split), vertical = downward, horizontal = outward,
// averaged over both edges; α from the velocities = 2·atan(v_hor / v_vert).
#include <vector>

#include "core/calibration.hpp"
#include "tracking/track_types.hpp"

namespace gd::tracking {

Velocities edge_velocities(const std::vector<FrameRecord>& records, long first_frame,
                           long last_frame, const Calibration& calibration, int min_points);

}  // namespace gd::tracking
