#include "data_samples/synthetic_droplet.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/generated_source.hpp"

namespace gd::samples {

namespace {

constexpr double kDeg = M_PI / 180.0;

}  // namespace

SyntheticDropletClip::SyntheticDropletClip(DropletClipParams p) : p_(p) {
  std::mt19937_64 rng(p_.seed);
  const double db = p_.bulk_mm / p_.mm_per_px, dd = p_.droplet_mm / p_.mm_per_px;
  const double area = static_cast<double>(p_.size.area());
  // Bulk particles are hard spheres: random sequential addition without overlaps (it jams
  // near an area fraction of 0.55), a cell grid finds the neighbours.
  const auto n = static_cast<std::size_t>(p_.bulk_area_fraction * area / (M_PI * db * db / 4.0));
  std::uniform_real_distribution<double> ux(0.0, p_.size.width), uy(0.0, p_.size.height), u(0, 1);
  const int gw = static_cast<int>(std::ceil(p_.size.width / db)) + 1;
  const int gh = static_cast<int>(std::ceil(p_.size.height / db)) + 1;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(gw * gh));
  for (std::size_t tries = 0; bulk_.size() < n && tries < 50 * n; ++tries) {
    const cv::Point2d q(ux(rng), uy(rng));
    const int gx = static_cast<int>(q.x / db), gy = static_cast<int>(q.y / db);
    bool free = true;
    for (int y = std::max(0, gy - 1); free && y <= std::min(gh - 1, gy + 1); ++y)
      for (int x = std::max(0, gx - 1); free && x <= std::min(gw - 1, gx + 1); ++x)
        for (std::size_t j : grid[static_cast<std::size_t>(y * gw + x)])
          if (cv::norm(bulk_[j] - q) < db) {
            free = false;
            break;
          }
    if (!free) continue;
    grid[static_cast<std::size_t>(gy * gw + gx)].push_back(bulk_.size());
    bulk_.push_back(q);
    tracer_.push_back(u(rng) < p_.tracer_fraction);
  }
  // Droplet particles on a jittered hexagonal lattice of touching spheres.
  std::normal_distribution<double> jit(0.0, 0.12 * dd);
  for (double y = 0; y < p_.size.height; y += dd * std::sqrt(3.0) / 2.0) {
    const double shift = (static_cast<long>(y / (dd * std::sqrt(3.0) / 2.0)) % 2) * dd / 2.0;
    for (double x = shift; x < p_.size.width; x += dd)
      lattice_.emplace_back(x + jit(rng), y + jit(rng));
  }
  if (p_.mode == DropletClipParams::Mode::Split) {
    // The daughters must be apart (more than two bulk diameters) when the band goes.
    const Shape s = shape(p_.split_frame);
    const double gap = (s.discs[1].c.x - s.discs[0].c.x) - s.discs[0].r - s.discs[1].r;
    if (gap < 2.0 * db)
      throw Error("synthetic droplet", "daughters still touch at the split frame");
  }
}

// Distance of the S1 point inside the shape's outermost extent. The outermost pixel centre lies
// on average ½ px inside it; an anchored slice grid then puts the edge inset·w + (w − 1)/2
// further in, a fixed grid inset·w further on average over the grid's phase.
double SyntheticDropletClip::edge_inset_px() const {
  const double w = p_.slice_px;
  return 0.5 + p_.inset * w + (p_.anchored_slices ? (w - 1.0) / 2.0 : 0.0);
}

double SyntheticDropletClip::y_h_mm(int frame) const {
  return p_.y_h_mm_per_frame * frame;
}

double SyntheticDropletClip::alpha_deg(int frame) const {
  return k1_deg() * std::exp(-p_.k2_per_mm * y_h_mm(frame)) + p_.alpha_asym_deg;
}

// X(y_h) = y_h·tan(α/2); at y_h → 0 the limit 2/(k1·k2) (k1 in radians).
double SyntheticDropletClip::half_width_mm(double y) const {
  const double k1 = k1_deg() * kDeg;
  if (y < 1e-6) return 2.0 / (k1 * p_.k2_per_mm);
  const double a = (k1_deg() * std::exp(-p_.k2_per_mm * y) + p_.alpha_asym_deg) * kDeg;
  return y * std::tan(a / 2.0);
}

cv::Point2d SyntheticDropletClip::left_edge_px(int frame) const {
  const double y = y_h_mm(frame);
  if (p_.mode == DropletClipParams::Mode::Straight) {
    const double r = p_.straight_diameter_mm / 2.0 / p_.mm_per_px;
    const double d = edge_inset_px();
    return {p_.origin_px.x - r + d, p_.origin_px.y + y / p_.mm_per_px};
  }
  return {p_.origin_px.x - half_width_mm(y) / p_.mm_per_px, p_.origin_px.y + y / p_.mm_per_px};
}

cv::Point2d SyntheticDropletClip::right_edge_px(int frame) const {
  const cv::Point2d l = left_edge_px(frame);
  return {2.0 * p_.origin_px.x - l.x, l.y};
}

SyntheticDropletClip::Shape SyntheticDropletClip::shape(int frame) const {
  Shape s;
  if (p_.mode == DropletClipParams::Mode::Empty) return s;
  const double d = edge_inset_px();
  if (p_.mode == DropletClipParams::Mode::Straight) {
    const double r = p_.straight_diameter_mm / 2.0 / p_.mm_per_px;
    const cv::Point2d e = left_edge_px(frame);
    const double h = std::sqrt(r * r - (r - d) * (r - d));
    s.discs.push_back({{p_.origin_px.x, e.y - h}, r});
    return s;
  }
  const double r = p_.daughter_radius_mm / p_.mm_per_px;
  const double h = std::sqrt(r * r - (r - d) * (r - d));
  const cv::Point2d el = left_edge_px(frame), er = right_edge_px(frame);
  const cv::Point2d cl(el.x + r - d, el.y - h), cr(er.x - r + d, er.y - h);
  if (p_.second_split_frame > 0 && frame >= p_.second_split_start) {
    // Each daughter divides into two discs of 0.7 r moving apart horizontally about its centre;
    // 2.5 bulk diameters apart at second_split_frame, and moving on.
    const double r2 = 0.7 * r, db = p_.bulk_mm / p_.mm_per_px;
    const double t = static_cast<double>(frame - p_.second_split_start) /
                     std::max(1, p_.second_split_frame - p_.second_split_start);
    const double g = 0.4 * r2 + t * (r2 + 1.25 * db - 0.4 * r2);  // half distance between the two
    for (const cv::Point2d& c : {cl, cr}) {
      const cv::Point2d base(c.x, c.y + (r - r2));  // same bottom as the daughter
      s.discs.push_back({{base.x - g, base.y}, r2});
      s.discs.push_back({{base.x + g, base.y}, r2});
    }
    std::sort(s.discs.begin(), s.discs.end(),
              [](const Disc& a, const Disc& b) { return a.c.x < b.c.x; });
    return s;
  }
  s.discs.push_back({cl, r});
  s.discs.push_back({cr, r});
  if (frame < p_.split_frame) {
    // The band thins from below, slowly at first and to nothing at the split frame.
    const double x = static_cast<double>(frame) / p_.split_frame;
    const double th = 2.0 * r * (1.0 - std::pow(x, 16.0));
    s.band = cv::Rect2d(cl.x, cl.y - r, cr.x - cl.x, th);
  }
  return s;
}

bool SyntheticDropletClip::inside(const Shape& s, cv::Point2d q) const {
  for (const auto& d : s.discs)
    if (std::hypot(q.x - d.c.x, q.y - d.c.y) <= d.r) return true;
  return s.band.area() > 0 && s.band.contains(q);
}

cv::Mat SyntheticDropletClip::truth_mask(int frame) const {
  const Shape s = shape(frame);
  cv::Mat m(p_.size, CV_8U, cv::Scalar(0));
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      if (inside(s, {static_cast<double>(x), static_cast<double>(y)})) m.at<uchar>(y, x) = 255;
  return m;
}

// The bulk jiggles a little from frame to frame (vibration), deterministically.
std::vector<cv::Point2d> SyntheticDropletClip::bulk_positions(int frame) const {
  std::mt19937_64 rng(p_.seed * 1000003ULL + static_cast<std::uint64_t>(frame));
  std::normal_distribution<double> jit(0.0, 0.3);
  std::vector<cv::Point2d> out(bulk_.size());
  for (std::size_t i = 0; i < bulk_.size(); ++i) {
    const double dx = jit(rng), dy = jit(rng);
    out[i] = bulk_[i] + cv::Point2d(dx, dy);
  }
  return out;
}

std::vector<cv::Point2d> SyntheticDropletClip::tracers(int frame) const {
  const Shape s = shape(frame);
  const std::vector<cv::Point2d> pos = bulk_positions(frame);
  std::vector<cv::Point2d> out;
  for (std::size_t i = 0; i < pos.size(); ++i)
    if (tracer_[i] && !inside(s, pos[i])) out.push_back(pos[i]);
  return out;
}

cv::Mat SyntheticDropletClip::render(int frame) const {
  const Shape s = shape(frame);
  const double db = p_.bulk_mm / p_.mm_per_px, dd = p_.droplet_mm / p_.mm_per_px;
  const gd::Appearance& a = p_.look;
  cv::Mat acc(p_.size, CV_64F, cv::Scalar(a.background));
  const std::vector<cv::Point2d> pos = bulk_positions(frame);
  for (std::size_t i = 0; i < bulk_.size(); ++i) {
    const cv::Point2d q = pos[i];
    if (inside(s, q)) continue;
    gd::draw_bead_max(acc, q, db, tracer_[i] ? a.tracer : a.bulk, a);
  }
  for (const auto& q : lattice_)
    if (inside(s, q)) gd::draw_bead_max(acc, q, dd, a.droplet, a);
  gd::SensorModel sensor = p_.sensor;
  sensor.seed = p_.seed * 7919ULL;
  return gd::expose(acc, sensor, static_cast<std::uint64_t>(frame));
}

std::unique_ptr<gd::FrameSource> droplet_source(std::shared_ptr<const SyntheticDropletClip> clip) {
  const auto& p = clip->params();
  return std::make_unique<gd::GeneratedSource>(
      "synthetic droplet", p.fps, p.size, p.frames,
      [clip](long i) { return clip->render(static_cast<int>(i)); });
}

void write_clip(const SyntheticDropletClip& clip, const std::string& path, int frames) {
  gd::FrameSinkOptions o;
  o.fps = clip.params().fps;
  auto sink = gd::create_frame_sink(path, o);
  const int n = frames < 0 ? clip.params().frames : frames;
  for (int i = 0; i < n; ++i) sink->write(clip.render(i));
  sink->commit();
}

}  // namespace gd::samples
