#include "tracking/droplet_underside.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace gd::tracking {

bool DropletUnderside::valid() const {
  return std::isfinite(left.x) && std::isfinite(left.y) && std::isfinite(right.x) &&
         std::isfinite(right.y) && right.x > left.x;
}

double DropletUnderside::chord_at(double x) const {
  const double w = (x - left.x) / (right.x - left.x);
  return left.y + w * (right.y - left.y);
}

double DropletUnderside::y_at(double x) const {
  const double c = chord_at(x);
  if (rise.size() < 2 || x < left.x || x > right.x) return c;
  const double pos = (x - left.x) / (right.x - left.x) * static_cast<double>(rise.size() - 1);
  const auto k = std::min(static_cast<std::size_t>(pos), rise.size() - 2);
  const double a = rise[k], b = rise[k + 1], t = pos - static_cast<double>(k);
  if (std::isfinite(a) && std::isfinite(b)) return c - (a + t * (b - a));
  if (std::isfinite(a) && t < 0.5) return c - a;
  if (std::isfinite(b) && t >= 0.5) return c - b;
  return c;
}

void follow_mask(DropletUnderside& u, const cv::Mat& mask, int subsample, cv::Point2d mask_left,
                 cv::Point2d mask_right) {
  u.rise.clear();
  DropletUnderside m;
  m.left = mask_left;
  m.right = mask_right;
  if (!u.valid() || !m.valid() || mask.empty() || subsample < 1) return;
  // One sample per mask column of the mask's own span.
  const int n = std::max(2, static_cast<int>(std::ceil((m.right.x - m.left.x) / subsample)) + 1);
  u.rise.assign(static_cast<std::size_t>(n), kNaN);
  for (int k = 0; k < n; ++k) {
    const double x = m.left.x + (m.right.x - m.left.x) * k / (n - 1);
    const int c = static_cast<int>(std::floor(x / subsample));
    if (c < 0 || c >= mask.cols) continue;
    for (int r = mask.rows - 1; r >= 0; --r)
      if (mask.at<std::uint8_t>(r, c) != 0) {
        u.rise[static_cast<std::size_t>(k)] =
            m.chord_at(x) - static_cast<double>(r * subsample + subsample - 1);
        break;
      }
  }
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
