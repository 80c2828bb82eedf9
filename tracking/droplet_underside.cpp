#include "tracking/droplet_underside.hpp"

#include <cmath>

namespace gd::tracking {

bool DropletUnderside::valid() const {
  return std::isfinite(left.x) && std::isfinite(left.y) && std::isfinite(right.x) &&
         std::isfinite(right.y) && right.x > left.x;
}

double DropletUnderside::y_at(double x) const {
  const double w = (x - left.x) / (right.x - left.x);
  return left.y + w * (right.y - left.y);
}

DropletUnderside underside_at(const std::vector<FrameRecord>& records, double t, double frame_dt,
                              double max_gap_frames) {
  DropletUnderside out;
  if (!std::isfinite(t)) return out;
  const FrameRecord* before = nullptr;
  const FrameRecord* after = nullptr;
  for (const FrameRecord& r : records) {
    if (!r.usable() || !std::isfinite(r.t_s)) continue;
    if (r.t_s <= t && (!before || r.t_s > before->t_s)) before = &r;
    if (r.t_s >= t && (!after || r.t_s < after->t_s)) after = &r;
  }
  const double half = 0.5 * frame_dt;
  if (before && after) {
    const double span = after->t_s - before->t_s;
    if (span > max_gap_frames * frame_dt + 1e-9) return out;
    const double w = span > 0 ? (t - before->t_s) / span : 0.0;
    out.left = before->left.px + w * (after->left.px - before->left.px);
    out.right = before->right.px + w * (after->right.px - before->right.px);
  } else if (before && t - before->t_s <= half + 1e-9) {
    out.left = before->left.px;
    out.right = before->right.px;
  } else if (after && after->t_s - t <= half + 1e-9) {
    out.left = after->left.px;
    out.right = after->right.px;
  }
  return out;
}

}  // namespace gd::tracking
