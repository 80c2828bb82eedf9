#include "sim/render/frame_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "core/error.hpp"

namespace gd::sim::render {

namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Length of [a, b] ∩ [lo, hi].
double overlap(double a, double b, double lo, double hi) {
  return std::max(0.0, std::min(b, hi) - std::max(a, lo));
}

}  // namespace

std::vector<BeadKind> assign_kinds(const std::vector<std::int32_t>& type, int droplet_type,
                                   double fraction, std::uint64_t seed) {
  if (!(fraction >= 0 && fraction <= 1))
    throw Error("--tracers", "tracer fraction must lie in [0, 1]");
  std::vector<BeadKind> kind(type.size(), BeadKind::Bulk);
  std::vector<std::pair<std::uint64_t, std::size_t>> bulk;
  for (std::size_t i = 0; i < type.size(); ++i) {
    if (type[i] == droplet_type)
      kind[i] = BeadKind::Droplet;
    else
      bulk.emplace_back(mix(mix(seed) ^ static_cast<std::uint64_t>(i)), i);
  }
  const auto n =
      static_cast<std::size_t>(std::llround(fraction * static_cast<double>(bulk.size())));
  std::nth_element(bulk.begin(), bulk.begin() + static_cast<std::ptrdiff_t>(n), bulk.end());
  for (std::size_t k = 0; k < n; ++k) kind[bulk[k].second] = BeadKind::Tracer;
  return kind;
}

FrameRenderer::FrameRenderer(const CameraSettings& c, const Box& box, std::vector<double> radius,
                             std::vector<BeadKind> kinds)
    : cam_(c), view_(c, box), radius_(std::move(radius)), kinds_(std::move(kinds)) {
  if (radius_.size() != kinds_.size())
    throw Error("renderer", "radius and kind arrays differ in length");
  layer_depth_m_ = c.layer_depth_mm * 1e-3;
  // One set of sprites per (kind, imaged diameter to 1/1000 px).
  std::map<std::pair<int, long>, std::uint16_t> index;
  sprite_of_.resize(radius_.size());
  for (std::size_t i = 0; i < radius_.size(); ++i) {
    const double d = 2 * radius_[i] * view_.px_per_m();
    const auto key = std::make_pair(static_cast<int>(kinds_[i]), std::lround(d * 1000.0));
    auto it = index.find(key);
    if (it == index.end()) {
      if (index.size() >= 256) throw Error("renderer", "more than 256 distinct bead sizes");
      it = index.emplace(key, static_cast<std::uint16_t>(sprites_.size())).first;
      sprites_.emplace_back(key.second / 1000.0, c.look.look(kinds_[i]), c.look);
      max_reach_ = std::max(max_reach_, sprites_.back().reach());
    }
    sprite_of_[i] = it->second;
  }
  const Box& b = view_.box();
  const int w = view_.size().width;
  col_inside_.resize(static_cast<std::size_t>(w));
  const double xl = view_.x_px(0.0), xr = view_.x_px(b.width);
  for (int x = 0; x < w; ++x)
    col_inside_[static_cast<std::size_t>(x)] =
        static_cast<float>(overlap(x - 0.5, x + 0.5, xl, xr));
}

void FrameRenderer::background_rows(cv::Mat& img, int row0, int row1, double delta) const {
  // The container's bottom and lid move with it; its side walls do not move sideways.
  const double top = view_.y_px(view_.box().height + delta), bottom = view_.y_px(delta);
  const float bg = static_cast<float>(cam_.look.background),
              wall = static_cast<float>(cam_.look.wall);
  for (int y = row0; y < row1; ++y) {
    const float fy = static_cast<float>(overlap(y - 0.5, y + 0.5, top, bottom));
    float* r = img.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x)
      r[x] = wall + fy * col_inside_[static_cast<std::size_t>(x)] * (bg - wall);
  }
}

void FrameRenderer::bin(std::span<const double> xyz, double delta) const {
  std::vector<Item>& items = items_;
  if (xyz.size() != 3 * kinds_.size())
    throw Error("renderer", "position array does not match the particle count");
  const cv::Size sz = view_.size();
  const int bands = (sz.height + kBand - 1) / kBand;
  items.clear();
  for (std::size_t i = 0; i < kinds_.size(); ++i) {
    const double z = xyz[3 * i + 2];
    if (!(z <= layer_depth_m_)) continue;  // also skips NaN
    const double px = view_.x_px(xyz[3 * i]), py = view_.y_px(xyz[3 * i + 1] + delta);
    const double reach = max_reach_ + 1;
    if (px < -reach || py < -reach || px > sz.width + reach || py > sz.height + reach) continue;
    items.push_back({static_cast<float>(px), static_cast<float>(py), static_cast<float>(z),
                     static_cast<std::int32_t>(i)});
  }
  std::vector<std::vector<std::int32_t>>& band = band_;
  band.resize(static_cast<std::size_t>(bands));
  for (auto& b : band) b.clear();
  for (std::size_t k = 0; k < items.size(); ++k) {
    const int r = sprites_[sprite_of_[static_cast<std::size_t>(items[k].id)]].reach() + 1;
    const int b0 = std::max(0, (static_cast<int>(std::floor(items[k].py)) - r) / kBand);
    const int b1 = std::min(bands - 1, (static_cast<int>(std::floor(items[k].py)) + r) / kBand);
    for (int b = b0; b <= b1; ++b)
      band[static_cast<std::size_t>(b)].push_back(static_cast<std::int32_t>(k));
  }
}

void FrameRenderer::draw(cv::Mat& img, std::span<const double> xyz, double delta) const {
  img.create(view_.size(), CV_32F);
  bin(xyz, delta);
  const std::vector<Item>& items = items_;
  auto& band = band_;
  const int nb = static_cast<int>(band.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < nb; ++b) {
    const int row0 = b * kBand, row1 = std::min(img.rows, row0 + kBand);
    background_rows(img, row0, row1, delta);
    auto& list = band[static_cast<std::size_t>(b)];
    // Farthest first (largest z), ties by id: a fixed order for every band.
    std::sort(list.begin(), list.end(), [&](std::int32_t a, std::int32_t c) {
      const Item &p = items[static_cast<std::size_t>(a)], &q = items[static_cast<std::size_t>(c)];
      return p.z != q.z ? p.z > q.z : p.id < q.id;
    });
    for (std::int32_t k : list) {
      const Item& it = items[static_cast<std::size_t>(k)];
      sprites_[sprite_of_[static_cast<std::size_t>(it.id)]].draw_over(img, {it.px, it.py}, row0,
                                                                      row1);
    }
  }
}

void FrameRenderer::ids(cv::Mat& out, std::span<const double> xyz, double delta) const {
  out.create(view_.size(), CV_32S);
  out.setTo(cv::Scalar(-1));
  bin(xyz, delta);
  const std::vector<Item>& items = items_;
  auto& band = band_;
  const int nb = static_cast<int>(band.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < nb; ++b) {
    const int row0 = b * kBand, row1 = std::min(out.rows, row0 + kBand);
    auto& list = band[static_cast<std::size_t>(b)];
    std::sort(list.begin(), list.end(), [&](std::int32_t a, std::int32_t c) {
      const Item &p = items[static_cast<std::size_t>(a)], &q = items[static_cast<std::size_t>(c)];
      return p.z != q.z ? p.z > q.z : p.id < q.id;
    });
    for (std::int32_t k : list) {
      const Item& it = items[static_cast<std::size_t>(k)];
      sprites_[sprite_of_[static_cast<std::size_t>(it.id)]].mark_ids(out, {it.px, it.py}, row0,
                                                                     row1, it.id);
    }
  }
}

}  // namespace gd::sim::render
