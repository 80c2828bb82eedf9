#include "validate/mask_compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "tracking/track_names.hpp"

namespace gd::validate {

namespace {

struct RepMasks {
  tracking::MaskFrames frames;
  std::vector<double> t;  // aligned
  double mm_per_px = 0, fps = 0;
  cv::Point2d origin_px;
};

std::vector<RepMasks> load(const Side& side, const SideCurves& curves) {
  std::vector<RepMasks> out;
  for (std::size_t i = 0; i < side.reps.size(); ++i) {
    const auto& rep = side.reps[i];
    RepMasks m;
    m.frames = tracking::read_masks(rep.track->folder / tracking::names::kMasksH5, rep.repetition);
    m.mm_per_px = rep.track->calibration.mm_per_px;
    m.fps = rep.track->calibration.fps;
    m.origin_px = curves.reps[i].origin_px;
    // The mask's time is its frame's time in edges.csv (the tracker's clock), aligned.
    const auto& recs = rep.data().records;
    for (long f : m.frames.frame) {
      double t = static_cast<double>(f) / m.fps;
      for (const auto& r : recs)
        if (r.frame == f) t = r.t_s;
      m.t.push_back(t - curves.reps[i].t0);
    }
    out.push_back(std::move(m));
  }
  return out;
}

// Index of the mask nearest to t, or -1 when none is within max_dt.
int nearest(const RepMasks& m, double t, double max_dt) {
  int best = -1;
  double bd = max_dt;
  for (std::size_t k = 0; k < m.t.size(); ++k)
    if (std::abs(m.t[k] - t) <= bd) {
      bd = std::abs(m.t[k] - t);
      best = static_cast<int>(k);
    }
  return best;
}

bool sample(const RepMasks& m, int k, double x_mm, double y_mm) {
  const cv::Mat& mk = m.frames.masks[static_cast<std::size_t>(k)];
  const double s = m.frames.subsample;
  const double px = m.origin_px.x + x_mm / m.mm_per_px, py = m.origin_px.y + y_mm / m.mm_per_px;
  // Mask pixel i covers full-size pixels [i·s, (i+1)·s): its centre is at i·s + (s−1)/2.
  const int i = static_cast<int>(std::lround((px - (s - 1) / 2) / s));
  const int j = static_cast<int>(std::lround((py - (s - 1) / 2) / s));
  if (i < 0 || j < 0 || i >= mk.cols || j >= mk.rows) return false;
  return mk.at<uchar>(j, i) != 0;
}

void bbox_mm(const RepMasks& m, int k, double& x0, double& x1, double& y0, double& y1) {
  const cv::Mat& mk = m.frames.masks[static_cast<std::size_t>(k)];
  const cv::Rect r = cv::boundingRect(mk);
  if (r.empty()) return;
  const double s = m.frames.subsample;
  x0 = std::min(x0, (r.x * s - m.origin_px.x) * m.mm_per_px);
  x1 = std::max(x1, ((r.x + r.width) * s - m.origin_px.x) * m.mm_per_px);
  y0 = std::min(y0, (r.y * s - m.origin_px.y) * m.mm_per_px);
  y1 = std::max(y1, ((r.y + r.height) * s - m.origin_px.y) * m.mm_per_px);
}

double mask_interval(const std::vector<RepMasks>& reps) {
  double dt = 0;
  for (const auto& r : reps)
    if (r.t.size() > 1) dt = std::max(dt, (r.t.back() - r.t.front()) / (r.t.size() - 1));
  return dt;
}

}  // namespace

Metric compare_masks(const Side& sim, const Side& exp, const Comparison& cmp, const Tolerances& tol,
                     std::vector<MaskMatch>& matches) {
  Metric m;
  m.id = "mask_iou";
  m.title = "droplet shape over time (mean mask IoU at matched times)";
  m.unit = "1";
  m.tolerance = tol.mask_iou_min;
  m.test = "value ≥ tolerance";
  const auto a = load(sim, cmp.sim), b = load(exp, cmp.exp);
  const double max_dt = 0.6 * std::max(mask_interval(a), mask_interval(b));
  const double cell =
      std::max(a[0].mm_per_px * a[0].frames.subsample, b[0].mm_per_px * b[0].frames.subsample);
  std::vector<double> ious;
  double worst = 1.0, worst_t = 0.0;
  for (std::size_t q = 0; q < b[0].t.size(); ++q) {
    const double t = b[0].t[q];
    if (t < cmp.t.front() - 1e-9 || t > cmp.t.back() + 1e-9) continue;
    std::vector<int> ka, kb;
    bool all = true;
    for (const auto& r : a) {
      ka.push_back(nearest(r, t, max_dt));
      all = all && ka.back() >= 0;
    }
    for (const auto& r : b) {
      kb.push_back(nearest(r, t, max_dt));
      all = all && kb.back() >= 0;
    }
    if (!all) continue;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (std::size_t i = 0; i < a.size(); ++i) bbox_mm(a[i], ka[i], x0, x1, y0, y1);
    for (std::size_t i = 0; i < b.size(); ++i) bbox_mm(b[i], kb[i], x0, x1, y0, y1);
    if (x1 < x0) continue;  // neither side shows a droplet
    long inter = 0, uni = 0;
    for (double y = y0 - 2 * cell; y <= y1 + 2 * cell; y += cell)
      for (double x = x0 - 2 * cell; x <= x1 + 2 * cell; x += cell) {
        // Several repetitions: the pixel is droplet where most of them say so.
        int va = 0, vb = 0;
        for (std::size_t i = 0; i < a.size(); ++i) va += sample(a[i], ka[i], x, y);
        for (std::size_t i = 0; i < b.size(); ++i) vb += sample(b[i], kb[i], x, y);
        const bool in_a = 2 * va >= static_cast<int>(a.size()) && va > 0;
        const bool in_b = 2 * vb >= static_cast<int>(b.size()) && vb > 0;
        inter += in_a && in_b;
        uni += in_a || in_b;
      }
    if (uni == 0) continue;
    const double iou = static_cast<double>(inter) / static_cast<double>(uni);
    ious.push_back(iou);
    if (iou < worst) {
      worst = iou;
      worst_t = t;
    }
    matches.push_back({t, iou, a[0].frames.frame[static_cast<std::size_t>(ka[0])],
                       b[0].frames.frame[static_cast<std::size_t>(kb[0])]});
  }
  if (ious.empty()) {
    m.not_comparable("no time at which both sides have a droplet mask");
    return m;
  }
  double s = 0;
  for (double v : ious) s += v;
  m.value = s / static_cast<double>(ious.size());
  m.detail = {{"matched_times", ious.size()},
              {"min_iou", worst},
              {"min_iou_time_s", worst_t},
              {"grid_mm", cell}};
  m.decide(true);
  return m;
}

}  // namespace gd::validate
