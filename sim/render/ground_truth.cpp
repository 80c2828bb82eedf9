#include "sim/render/ground_truth.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/leading_edges.hpp"
#include "core/table_one.hpp"

namespace gd::sim::render {

namespace tn = truth_names;

std::string truth_frame_group(long frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frames/%06ld", frame);
  return buf;
}

TruthSettings TruthSettings::from_tools() {
  TruthSettings s;
  s.slice_px = LeadingEdgeDefaults::kSlicePx;
  s.inset_slices = LeadingEdgeDefaults::kInsetSlices;
  s.anchored_slices = LeadingEdgeDefaults::kAnchored;
  s.droplet_mm = 1e3 * table_one::kExperimentDroplet.diameter_m;
  s.min_area_mm2 = LeadingEdgeDefaults::kMinAreaMm2;
  return s;
}

TruthBuilder::TruthBuilder(const FrameRenderer& r, const TruthSettings& s)
    : r_(r),
      s_(s),
      grid_(make_grid(cv::Rect(0, 0, r.view().size().width, r.view().size().height), s.window,
                      s.overlap)) {
  for (std::size_t i = 0; i < r.kinds().size(); ++i)
    if (r.kinds()[i] == BeadKind::Droplet) droplet_all_.push_back(static_cast<std::int32_t>(i));
}

const FrameTruth& TruthBuilder::build(long frame, double t, double delta, const cv::Mat& ids,
                                      std::span<const double> now, std::span<const double> next,
                                      double delta_next) {
  const CameraView& v = r_.view();
  const auto& kinds = r_.kinds();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FrameTruth& f = f_;
  f.droplet_px.clear();
  f.droplet_ids.clear();
  f.frame = frame;
  f.time = t;
  f.delta = delta;
  const cv::Size sz = v.size();
  f.droplet_mask.create(sz, CV_8U);
  f.droplet_mask.setTo(cv::Scalar(0));
  // Per pixel: whether a bulk bead is seen, and its displacement to the next frame.
  bulk_.create(sz, CV_32F);
  du_.create(sz, CV_32F);
  dv_.create(sz, CV_32F);
  seen_.assign(kinds.size(), 0);
  std::vector<char>& seen = seen_;
  const bool has_next = next.size() == now.size() && !next.empty();
  for (int y = 0; y < sz.height; ++y) {
    const std::int32_t* r = ids.ptr<std::int32_t>(y);
    std::uint8_t* m = f.droplet_mask.ptr<std::uint8_t>(y);
    float *b = bulk_.ptr<float>(y), *pu = du_.ptr<float>(y), *pv = dv_.ptr<float>(y);
    for (int x = 0; x < sz.width; ++x) {
      b[x] = pu[x] = pv[x] = 0.0f;
      if (r[x] < 0) continue;
      const auto i = static_cast<std::size_t>(r[x]);
      seen[i] = 1;
      if (kinds[i] == BeadKind::Droplet) {
        m[x] = 255;
      } else if (has_next) {
        b[x] = 1.0f;
        pu[x] = static_cast<float>(v.x_px(next[3 * i]) - v.x_px(now[3 * i]));
        pv[x] = static_cast<float>(v.y_px(next[3 * i + 1] + delta_next) -
                                   v.y_px(now[3 * i + 1] + delta));
      }
    }
  }
  for (std::size_t i = 0; i < kinds.size(); ++i)
    if (seen[i] && kinds[i] == BeadKind::Droplet) {
      f.droplet_px.push_back(v.x_px(now[3 * i]));
      f.droplet_px.push_back(v.y_px(now[3 * i + 1] + delta));
      f.droplet_ids.push_back(static_cast<std::int32_t>(i));
    }
  // Split truth from all droplet beads in 3-D, not only those the camera sees.
  const DropletComponents dc = droplet_components(now, r_.radius(), droplet_all_, s_.components);
  f.daughters = dc.daughters;
  f.shares[0] = dc.largest;
  f.shares[1] = dc.second;
  // And from those the camera sees: the front layer's band can part while the beads behind it
  // still hold the halves together, and the picture is all a tracker has.
  f.daughters_seen = droplet_components(now, r_.radius(), f.droplet_ids, s_.components).daughters;
  // Window means through integral images.
  cv::Mat &sb = sb_, &su = su_, &sv = sv_;
  cv::integral(bulk_, sb, CV_64F);
  cv::integral(du_, su, CV_64F);
  cv::integral(dv_, sv, CV_64F);
  f.u = cv::Mat(grid_.ny, grid_.nx, CV_64F, cv::Scalar(nan));
  f.v = cv::Mat(grid_.ny, grid_.nx, CV_64F, cv::Scalar(nan));
  f.bulk_pixels = cv::Mat(grid_.ny, grid_.nx, CV_32S, cv::Scalar(0));
  const auto box = [&](const cv::Mat& s, int x0, int y0) {
    const int x1 = x0 + grid_.size, y1 = y0 + grid_.size;
    return s.at<double>(y1, x1) - s.at<double>(y0, x1) - s.at<double>(y1, x0) +
           s.at<double>(y0, x0);
  };
  for (int j = 0; j < grid_.ny; ++j)
    for (int i = 0; i < grid_.nx; ++i) {
      const double n = box(sb, grid_.x0(i), grid_.y0(j));
      f.bulk_pixels.at<std::int32_t>(j, i) = static_cast<std::int32_t>(std::lround(n));
      if (n < 0.5) continue;
      f.u.at<double>(j, i) = box(su, grid_.x0(i), grid_.y0(j)) / n;
      f.v.at<double>(j, i) = box(sv, grid_.x0(i), grid_.y0(j)) / n;
    }
  // Leading edges: the droplet region the seen beads form, then the tracker's slices.
  for (double& e : f.edges) e = nan;
  const double mm_per_px = 1e3 / v.px_per_m();
  const int dd =
      std::max(1, 2 * static_cast<int>(std::lround(s_.droplet_mm / mm_per_px / 2.0)) + 1);
  // Only around the droplet beads seen (a slice-aligned box, so fixed slice grids keep their
  // phase): the rest of the frame holds no droplet.
  if (f.droplet_ids.empty()) return f;
  double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
  for (std::size_t k = 0; k + 1 < f.droplet_px.size(); k += 2) {
    bx0 = std::min(bx0, f.droplet_px[k]), bx1 = std::max(bx1, f.droplet_px[k]);
    by0 = std::min(by0, f.droplet_px[k + 1]), by1 = std::max(by1, f.droplet_px[k + 1]);
  }
  const int pad = 2 * dd + 8, w = std::max(1, s_.slice_px);
  int rx0 = std::max(0, static_cast<int>(bx0) - pad);
  rx0 -= rx0 % w;
  const int ry0 = std::max(0, static_cast<int>(by0) - pad);
  const int rx1 = std::min(sz.width, static_cast<int>(bx1) + pad + 1);
  const int ry1 = std::min(sz.height, static_cast<int>(by1) + pad + 1);
  if (rx1 <= rx0 || ry1 <= ry0) return f;
  const cv::Rect roi(rx0, ry0, rx1 - rx0, ry1 - ry0);
  cv::Mat& region = region_;
  cv::morphologyEx(f.droplet_mask(roi), region, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {dd, dd}));
  cv::Mat &lab = lab_, &stats = stats_, &cent = cent_;
  const int n = cv::connectedComponentsWithStats(region, lab, stats, cent, 8, CV_32S);
  std::vector<int> keep;
  const double min_px = s_.min_area_mm2 / (mm_per_px * mm_per_px);
  for (int l = 1; l < n; ++l)
    if (stats.at<int>(l, cv::CC_STAT_AREA) >= min_px) keep.push_back(l);
  if (!keep.empty()) {
    const auto prof = bottom_profile(lab, keep);
    const auto e = leading_edges(prof, s_.slice_px, s_.inset_slices,
                                 s_.anchored_slices ? SliceGrid::Anchored : SliceGrid::Fixed);
    if (e.left.valid() && e.right.valid()) {
      f.edges[0] = e.left.px.x + roi.x;
      f.edges[1] = e.left.px.y + roi.y;
      f.edges[2] = e.right.px.x + roi.x;
      f.edges[3] = e.right.px.y + roi.y;
    }
  }
  return f;
}

TruthWriter::TruthWriter(const std::filesystem::path& path, const Provenance& prov,
                         const WindowGrid& grid, const TruthSettings& s,
                         const std::vector<BeadKind>& kinds)
    : w_(path, prov), s_(s) {
  w_.write(tn::kGridX, grid.xs(), "px");
  w_.write(tn::kGridY, grid.ys(), "px");
  w_.attribute(tn::kGridX, "window", static_cast<double>(grid.size));
  w_.attribute(tn::kGridX, "overlap", s.overlap);
  std::vector<std::uint8_t> k(kinds.size());
  for (std::size_t i = 0; i < kinds.size(); ++i) k[i] = static_cast<std::uint8_t>(kinds[i]);
  w_.write(tn::kKind, k, "1");
  w_.attribute("/", "slice_px", static_cast<double>(s.slice_px));
  w_.attribute("/", "inset_slices", static_cast<double>(s.inset_slices));
  w_.attribute("/", "slice_grid", std::string(s.anchored_slices ? "anchored" : "fixed"));
}

void TruthWriter::write(const FrameTruth& f) {
  const std::string g = truth_frame_group(f.frame);
  const auto mat_dims = [](const cv::Mat& m) {
    return H5Dims{static_cast<unsigned long long>(m.rows), static_cast<unsigned long long>(m.cols)};
  };
  w_.write<std::uint8_t>(g + "/" + tn::kMask,
                         {f.droplet_mask.ptr<std::uint8_t>(), f.droplet_mask.total()},
                         mat_dims(f.droplet_mask), "1");
  w_.write<double>(g + "/" + tn::kDropletPx, f.droplet_px, {f.droplet_px.size() / 2, 2}, "px");
  w_.write(g + "/" + tn::kDropletIds, f.droplet_ids, "1");
  w_.write<double>(g + "/" + tn::kU, {f.u.ptr<double>(), f.u.total()}, mat_dims(f.u), "px/frame");
  w_.write<double>(g + "/" + tn::kV, {f.v.ptr<double>(), f.v.total()}, mat_dims(f.v), "px/frame");
  w_.write<std::int32_t>(g + "/" + tn::kBulkPixels,
                         {f.bulk_pixels.ptr<std::int32_t>(), f.bulk_pixels.total()},
                         mat_dims(f.bulk_pixels), "px");
  w_.attribute(g, "time", f.time);
  w_.attribute(g, "container_displacement", f.delta);
  w_.attribute(g, tn::kDaughters, static_cast<double>(f.daughters));
  w_.attribute(g, tn::kDaughtersSeen, static_cast<double>(f.daughters_seen));
  edges_.insert(edges_.end(), std::begin(f.edges), std::end(f.edges));
  time_.push_back(f.time);
  daughters_.push_back(f.daughters);
  daughters_seen_.push_back(f.daughters_seen);
  shares_.insert(shares_.end(), std::begin(f.shares), std::end(f.shares));
}

void TruthWriter::commit() {
  w_.write<double>(tn::kEdges, edges_, {time_.size(), 4}, "px");
  w_.write(tn::kTime, time_, "s");
  const std::vector<std::int32_t> d(daughters_.begin(), daughters_.end());
  w_.write(tn::kDaughters, d, "1");
  w_.write<double>(tn::kShares, shares_, {time_.size(), 2}, "1");
  const std::vector<std::int32_t> ds(daughters_seen_.begin(), daughters_seen_.end());
  w_.write(tn::kDaughtersSeen, ds, "1");
  const ComponentSettings& c = s_.components;
  w_.attribute("/", tn::kDetachment, detachment_time(time_, daughters_, c.persist_s));
  w_.attribute("/", tn::kDetachmentSeen, detachment_time(time_, daughters_seen_, c.persist_s));
  w_.attribute("/", "gap_fraction", c.gap_fraction);
  w_.attribute("/", "min_fraction", c.min_fraction);
  w_.attribute("/", "persist_s", c.persist_s);
  w_.commit();
}

TruthReader::TruthReader(const std::filesystem::path& path) : r_(path) {
  if (!r_.has(tn::kTime) || !r_.has(tn::kEdges))
    throw Error(path.string(), "not a granudrop ground-truth file (no /time)");
  time_ = r_.read<double>(tn::kTime);
  edges_ = r_.read<double>(tn::kEdges);
}

std::array<double, 4> TruthReader::edges(long k) const {
  const auto i = 4 * static_cast<std::size_t>(k);
  return {edges_.at(i), edges_.at(i + 1), edges_.at(i + 2), edges_.at(i + 3)};
}

cv::Mat TruthReader::grid_field(long k, const char* name, int type) const {
  const std::string n = truth_frame_group(k) + "/" + name;
  const H5Dims d = r_.dims(n);
  cv::Mat m(static_cast<int>(d.at(0)), static_cast<int>(d.at(1)), type);
  if (type == CV_8U) {
    const auto v = r_.read<std::uint8_t>(n);
    std::copy(v.begin(), v.end(), m.ptr<std::uint8_t>());
  } else if (type == CV_32S) {
    const auto v = r_.read<std::int32_t>(n);
    std::copy(v.begin(), v.end(), m.ptr<std::int32_t>());
  } else {
    const auto v = r_.read<double>(n);
    std::copy(v.begin(), v.end(), m.ptr<double>());
  }
  return m;
}

cv::Mat TruthReader::droplet_mask(long k) const {
  return grid_field(k, tn::kMask, CV_8U);
}
cv::Mat TruthReader::bulk_u(long k) const {
  return grid_field(k, tn::kU, CV_64F);
}
cv::Mat TruthReader::bulk_v(long k) const {
  return grid_field(k, tn::kV, CV_64F);
}
cv::Mat TruthReader::bulk_pixels(long k) const {
  return grid_field(k, tn::kBulkPixels, CV_32S);
}

std::vector<cv::Point2d> TruthReader::droplet_px(long k) const {
  const auto v = r_.read<double>(truth_frame_group(k) + "/" + tn::kDropletPx);
  std::vector<cv::Point2d> out;
  for (std::size_t i = 0; i + 1 < v.size(); i += 2) out.emplace_back(v[i], v[i + 1]);
  return out;
}

std::vector<double> TruthReader::grid_x() const {
  return r_.read<double>(tn::kGridX);
}
std::vector<double> TruthReader::grid_y() const {
  return r_.read<double>(tn::kGridY);
}

std::vector<int> TruthReader::daughter_counts(const char* dataset) const {
  if (!r_.has(dataset)) return {};
  const auto d = r_.read<std::int32_t>(dataset);
  return {d.begin(), d.end()};
}

double TruthReader::root_number(const char* attribute) const {
  return r_.has_attribute("/", attribute) ? r_.number_attribute("/", attribute)
                                          : std::numeric_limits<double>::quiet_NaN();
}

std::vector<int> TruthReader::daughters() const {
  return daughter_counts(tn::kDaughters);
}

double TruthReader::detachment_time() const {
  return root_number(tn::kDetachment);
}

std::vector<int> TruthReader::daughters_seen() const {
  return daughter_counts(tn::kDaughtersSeen);
}

double TruthReader::detachment_time_seen() const {
  return root_number(tn::kDetachmentSeen);
}

std::vector<BeadKind> TruthReader::kinds() const {
  const auto k = r_.read<std::uint8_t>(tn::kKind);
  std::vector<BeadKind> out(k.size());
  for (std::size_t i = 0; i < k.size(); ++i) out[i] = static_cast<BeadKind>(k[i]);
  return out;
}

}  // namespace gd::sim::render
