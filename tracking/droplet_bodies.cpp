#include "tracking/droplet_bodies.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "tracking/track_types.hpp"

namespace gd::tracking {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      auto& p = parent[static_cast<std::size_t>(i)];
      p = parent[static_cast<std::size_t>(p)];
      i = p;
    }
    return i;
  }
  bool join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent[static_cast<std::size_t>(b)] = a;
    return true;
  }
};

// The width of F at a pixel whose distance to the nearest pixel outside F is `dt`: the pixel
// rows of a straight band n px thick have dt ≤ (n + 1)/2 at their middle.
double width_of(double dt) {
  return std::max(0.0, 2.0 * dt - 1.0);
}

// Merge tree of the superlevel sets of DT over F (8-connected): lobes and the necks between
// them (see the header).
void merge_tree(const cv::Mat& dt, const BodyParams& p, Bodies& out) {
  const int w = dt.cols, h = dt.rows;
  std::vector<std::pair<float, int>> order;
  for (int y = 0; y < h; ++y) {
    const float* d = dt.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      if (d[x] > 0.f) order.emplace_back(d[x], y * w + x);
  }
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  const double lobe_min = 0.5 * (p.lobe_min_diameters * p.droplet_px + 1.0);  // as a DT value
  const double persistence = p.lobe_persistence_diameters * p.droplet_px;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<int> parent(n, -1);  // -1: not yet in a superlevel set
  std::vector<int> peak(n, -1);    // per root: the pixel of its maximum
  std::vector<int> lobe(n, -1);    // per root: its lobe, once it is known to be one
  auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      auto& q = parent[static_cast<std::size_t>(i)];
      q = parent[static_cast<std::size_t>(q)];
      i = q;
    }
    return i;
  };
  auto peak_value = [&](int root) {
    const int k = peak[static_cast<std::size_t>(root)];
    return static_cast<double>(dt.ptr<float>(k / w)[k % w]);
  };
  auto lobe_of = [&](int root) {
    int& l = lobe[static_cast<std::size_t>(root)];
    if (l < 0) {
      const int k = peak[static_cast<std::size_t>(root)];
      l = static_cast<int>(out.lobes.size());
      out.lobes.push_back({{k % w, k / w}, peak_value(root), 0});
    }
    return l;
  };
  for (const auto& [v, i] : order) {
    parent[static_cast<std::size_t>(i)] = i;
    peak[static_cast<std::size_t>(i)] = i;
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
        const int j = yy * w + xx;
        if (parent[static_cast<std::size_t>(j)] < 0) continue;
        int a = find(i), b = find(j);
        if (a == b) continue;
        // `a` is the elder (the higher maximum; ties to the first in scan order).
        const double pa = peak_value(a), pb = peak_value(b);
        if (pb > pa ||
            (pb == pa && peak[static_cast<std::size_t>(b)] < peak[static_cast<std::size_t>(a)]))
          std::swap(a, b);
        if (peak_value(b) >= lobe_min && peak_value(b) - v >= persistence) {
          const int lb = lobe_of(b), la = lobe_of(a);
          out.necks.push_back({la, lb, width_of(v)});
        }
        parent[static_cast<std::size_t>(b)] = a;
      }
  }
  // The maximum of each part of F is a lobe when it is large enough.
  for (const auto& [v, i] : order) {
    if (parent[static_cast<std::size_t>(i)] != i) continue;
    if (peak_value(i) >= lobe_min) lobe_of(i);
  }
}

// A disc of diameter d on the pixel grid: each weight is the share of its pixel that the disc
// covers (4 × 4 subsamples), so that the disc has its area at any d, even 3 px.
cv::Mat particle_disc(double d) {
  const int half = std::max(1, static_cast<int>(std::ceil(d / 2.0 - 0.5)));
  cv::Mat k(2 * half + 1, 2 * half + 1, CV_32F, cv::Scalar(0));
  for (int y = -half; y <= half; ++y)
    for (int x = -half; x <= half; ++x) {
      int in = 0;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx)
          in += std::hypot(x - 0.375 + 0.25 * sx, y - 0.375 + 0.25 * sy) <= d / 2.0;
      k.at<float>(y + half, x + half) = static_cast<float>(in) / 16.f;
    }
  return k;
}

// The holes of the droplet's texture, as the radius [px] of a disc that closes them: a droplet
// whose particles are interleaved with bulk beads (in the independent clip they covered about
// 60 % of its area; lighting, depth of field and compression thin the texture further) is a
// percolating cloud at particle resolution, and its band falls apart into particles long before
// the band's envelope is thinner than one particle. The holes are the dark pixels of the coarse
// components' interior (eroded by two particle diameters, so that the outline's notches do not
// count) in pieces of dark no larger than a disc 3 d across: a larger piece is no hole of the
// texture but bed between lobes that the coarse view holds (its closing bridges such gaps).
// Each hole pixel counts with its distance to the nearest white pixel; the 95th percentile of
// those distances is the typical largest hole's inscribed radius.
double hole_radius_px(const cv::Mat& white01, const cv::Mat& coarse_labels, double d) {
  cv::Mat inside;
  cv::compare(coarse_labels, 0, inside, cv::CMP_GT);
  const int e = static_cast<int>(std::lround(2.0 * d));
  cv::erode(inside, inside,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * e + 1, 2 * e + 1)));
  if (cv::countNonZero(inside) < 50) return 0.0;
  cv::Mat dark, dist, pieces, stats, centroids;
  cv::compare(white01, 0.5f, dark, cv::CMP_LT);
  cv::distanceTransform(dark, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::Mat dark_inside = dark & inside;
  cv::connectedComponentsWithStats(dark_inside, pieces, stats, centroids, 8, CV_32S);
  const double largest_hole = M_PI * 2.25 * d * d;
  std::vector<float> holes;
  for (int y = 0; y < dist.rows; ++y) {
    const int* l = pieces.ptr<int>(y);
    const float* dd = dist.ptr<float>(y);
    for (int x = 0; x < dist.cols; ++x)
      if (l[x] > 0 && stats.at<int>(l[x], cv::CC_STAT_AREA) <= largest_hole) holes.push_back(dd[x]);
  }
  if (holes.empty()) return 0.0;
  auto q =
      holes.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(holes.size() - 1));
  std::nth_element(holes.begin(), q, holes.end());
  return static_cast<double>(*q);
}

}  // namespace

Bodies find_bodies(const cv::Mat& white, const Components& coarse, const BodyParams& p,
                   const cv::Mat& zone) {
  Bodies out;
  out.region = cv::Mat(white.size(), CV_8U, cv::Scalar(0));
  // Only the neighbourhood of the components matters (not the tracers elsewhere in the frame).
  cv::Rect box;
  for (const auto& c : coarse.list) box |= c.bbox;
  if (box.empty()) {
    out.components = coarse;
    return out;
  }
  const int m = static_cast<int>(std::ceil(2.0 * p.lobe_min_diameters * p.droplet_px)) + 2;
  box = cv::Rect(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m) &
        cv::Rect({}, white.size());
  const cv::Mat cl = coarse.labels(box);

  // F: where a disc of diameter d centred on the pixel covers at least a third of the white
  // that such a disc covers inside the droplet (the median over the components' pixels). On a
  // packing of particles this level lies on the particles' envelope: a row of touching
  // particles counts as a strip d wide (the notches between them are averaged away) and a gap
  // wider than about d/2 stays open. A third, not a half: the outer particles of a packing
  // cover less of the disc than the inside does; with a half the bands of the synthetic
  // packings of tests/tracking/band_clip.hpp came out 0.4 d too thin (docs/architecture.md,
  // Tracker).
  const cv::Mat disc = particle_disc(p.droplet_px);
  cv::Mat white01, cover;
  cv::compare(white(box), 0, white01, cv::CMP_GT);
  white01.convertTo(white01, CV_32F, 1.0 / 255.0);
  // Measured only when it can be used (--keep-sparse-texture leaves every texture as it is).
  const double holes = p.close_sparse_texture ? hole_radius_px(white01, cl, p.droplet_px) : 0.0;
  // A sparse texture's holes are closed with their own radius, never more than 1.5 d: the
  // closing also bridges a gap narrower than its diameter between detached lobes. Twice the
  // radius (which closed runs of missing particles along a band too) missed the split of the
  // `split` preset's footage, whose full droplet shows bulk beads in front as 0.77 d holes
  // (bench/RESULTS.md, "bed200_D30 again, to 3.6 s"). A full packing is left as it is: its holes
  // are the notches between touching particles, about d/3 as imaged (0.35 d on
  // tests/tracking/band_clip.hpp's packings), while a single missing particle leaves d/2.
  if (const int r = static_cast<int>(std::lround(std::min(1.5 * p.droplet_px, holes)));
      p.close_sparse_texture && holes >= 0.45 * p.droplet_px && r >= 1)
    cv::morphologyEx(white01, white01, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  cv::filter2D(white01, cover, CV_32F, disc / cv::sum(disc)[0], {-1, -1}, 0, cv::BORDER_CONSTANT);
  std::vector<float> inside;
  for (int y = 0; y < cover.rows; ++y) {
    const int* l = cl.ptr<int>(y);
    const float* c = cover.ptr<float>(y);
    for (int x = 0; x < cover.cols; ++x)
      if (l[x] > 0) inside.push_back(c[x]);
  }
  double full = 1.0;
  if (!inside.empty()) {
    auto mid = inside.begin() + static_cast<std::ptrdiff_t>(inside.size() / 2);
    std::nth_element(inside.begin(), mid, inside.end());
    full = std::max(0.2, static_cast<double>(*mid));
  }
  const double level = full / 3.0;
  cv::Mat region = out.region(box);
  cv::compare(cover, level, region, cv::CMP_GE);
  // The merge tree runs on F at twice the resolution (the cover interpolated): on the pixel
  // grid the width 2·DT − 1 of a straight band moves in steps of 2 px, most of a particle
  // diameter of 3 px; at half pixels the steps are 1 px.
  cv::Mat cover2, region2, dt2, dt;
  cv::resize(cover, cover2, {}, 2.0, 2.0, cv::INTER_LINEAR);
  cv::compare(cover2, level, region2, cv::CMP_GE);
  cv::distanceTransform(region2, dt2, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  BodyParams p2 = p;
  p2.droplet_px = 2.0 * p.droplet_px;
  merge_tree(dt2, p2, out);
  for (auto& l : out.lobes) {  // to the crop's pixels; to the frame's at the end
    l.peak = {std::min(l.peak.x / 2, box.width - 1), std::min(l.peak.y / 2, box.height - 1)};
    l.radius_px *= 0.5;
  }
  for (auto& n : out.necks) n.width_px *= 0.5;
  // DT on the pixel grid, in px: the width there is 2·dt − ½.
  cv::resize(dt2, dt, box.size(), 0, 0, cv::INTER_NEAREST);
  dt *= 0.5;

  // Groups of lobes joined by necks at least the join width wide.
  const double join = p.join_diameters * p.droplet_px;
  UnionFind groups(out.lobes.size());
  for (const auto& nk : out.necks)
    if (nk.width_px >= join) groups.join(nk.a, nk.b);
  // Per coarse component, the groups of the lobes in it.
  std::vector<std::vector<int>> groups_in(coarse.list.size() + 1);
  for (std::size_t i = 0; i < out.lobes.size(); ++i) {
    const int c = cl.at<int>(out.lobes[i].peak);
    if (c <= 0) continue;
    auto& g = groups_in[static_cast<std::size_t>(c)];
    const int r = groups.find(static_cast<int>(i));
    if (std::find(g.begin(), g.end(), r) == g.end()) g.push_back(r);
  }
  // Body numbers: one per group, one per component without lobes, in the order of the
  // components.
  std::map<int, int> body_of_group;
  std::vector<int> body_of_coarse(coarse.list.size() + 1, 0);
  int bodies = 0;
  bool cut = false;
  for (std::size_t c = 1; c <= coarse.list.size(); ++c) {
    const auto& g = groups_in[c];
    if (g.empty()) {
      body_of_coarse[c] = ++bodies;
      continue;
    }
    for (int r : g)
      if (!body_of_group.count(r)) body_of_group[r] = ++bodies;
    if (g.size() == 1)
      body_of_coarse[c] = body_of_group[g.front()];
    else
      cut = true;
  }
  cv::Mat labels(coarse.labels.size(), CV_32S, cv::Scalar(0));
  cv::Mat lc = labels(box);
  for (int y = 0; y < cl.rows; ++y) {
    const int* in = cl.ptr<int>(y);
    int* o = lc.ptr<int>(y);
    for (int x = 0; x < cl.cols; ++x)
      if (in[x] > 0) o[x] = body_of_coarse[static_cast<std::size_t>(in[x])];
  }
  if (cut) {
    // Each pixel of a component holding several bodies goes to the nearest core (F where a
    // disc of the join width fits) of one of them.
    cv::Mat core = dt >= 0.5 * (join + 0.5), core_labels;
    core.convertTo(core, CV_8U);
    cv::connectedComponents(core, core_labels, 8, CV_32S);
    std::map<int, int> body_of_core;
    for (std::size_t i = 0; i < out.lobes.size(); ++i) {
      const int c = cl.at<int>(out.lobes[i].peak);
      if (c <= 0 || groups_in[static_cast<std::size_t>(c)].size() < 2) continue;
      const int q = core_labels.at<int>(out.lobes[i].peak);
      if (q > 0) body_of_core[q] = body_of_group[groups.find(static_cast<int>(i))];
    }
    cv::Mat seeds(cl.size(), CV_8U, cv::Scalar(255));
    for (int y = 0; y < cl.rows; ++y) {
      const int* q = core_labels.ptr<int>(y);
      uchar* sd = seeds.ptr<uchar>(y);
      for (int x = 0; x < cl.cols; ++x)
        if (q[x] > 0 && body_of_core.count(q[x])) sd[x] = 0;
    }
    cv::Mat dist, nearest;
    cv::distanceTransform(seeds, dist, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::map<int, int> body_of_seed;  // the seeds' own labels to their bodies
    for (int y = 0; y < cl.rows; ++y)
      for (int x = 0; x < cl.cols; ++x)
        if (!seeds.at<uchar>(y, x))
          body_of_seed[nearest.at<int>(y, x)] = body_of_core[core_labels.at<int>(y, x)];
    for (int y = 0; y < cl.rows; ++y) {
      const int* in = cl.ptr<int>(y);
      const int* nr = nearest.ptr<int>(y);
      int* o = lc.ptr<int>(y);
      for (int x = 0; x < cl.cols; ++x)
        if (in[x] > 0 && groups_in[static_cast<std::size_t>(in[x])].size() > 1) {
          const auto it = body_of_seed.find(nr[x]);
          o[x] = it == body_of_seed.end() ? 0 : it->second;
        }
    }
  }
  for (auto& l : out.lobes) {
    l.body = lc.at<int>(l.peak);
    l.peak += box.tl();
  }
  out.components = components_from_labels(labels, bodies, zone);
  return out;
}

double band_width_px(const Bodies& b, const std::vector<int>& lobes) {
  if (lobes.size() < 2) return kNaN;
  std::vector<const Neck*> necks;
  for (const auto& n : b.necks) necks.push_back(&n);
  std::sort(necks.begin(), necks.end(),
            [](const Neck* x, const Neck* y) { return x->width_px > y->width_px; });
  UnionFind uf(b.lobes.size());
  auto together = [&] {
    const int r = uf.find(lobes.front());
    for (int l : lobes)
      if (uf.find(l) != r) return false;
    return true;
  };
  for (const Neck* n : necks)
    if (uf.join(n->a, n->b) && together()) return n->width_px;
  return 0.0;
}

}  // namespace gd::tracking
