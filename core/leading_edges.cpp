#include "core/leading_edges.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"

namespace gd {

const char* to_string(SliceGrid g) {
  return g == SliceGrid::Anchored ? "anchored" : "fixed";
}

SliceGrid slice_grid_from_string(const std::string& s) {
  if (s == "anchored") return SliceGrid::Anchored;
  if (s == "fixed") return SliceGrid::Fixed;
  throw Error("--slice-grid", "must be 'anchored' or 'fixed', not '" + s + "'");
}

int BottomProfile::bottom(int x0, int x1) const {
  x0 = std::max(0, x0);
  x1 = std::min(static_cast<int>(column_bottom.size()) - 1, x1);
  int b = -1;
  for (int x = x0; x <= x1; ++x) b = std::max(b, column_bottom[static_cast<std::size_t>(x)]);
  return b;
}

BottomProfile bottom_profile(const cv::Mat& lab, const std::vector<int>& labels) {
  if (lab.type() != CV_32SC1) throw Error("bottom profile", "expected a CV_32S label image");
  BottomProfile p;
  p.column_bottom.assign(static_cast<std::size_t>(lab.cols), -1);
  if (labels.empty()) return p;
  const int max_label = *std::max_element(labels.begin(), labels.end());
  std::vector<char> in(static_cast<std::size_t>(max_label) + 1, 0);
  for (int l : labels)
    if (l > 0) in[static_cast<std::size_t>(l)] = 1;
  for (int y = 0; y < lab.rows; ++y) {
    const int* r = lab.ptr<int>(y);
    for (int x = 0; x < lab.cols; ++x)
      if (r[x] > 0 && r[x] <= max_label && in[static_cast<std::size_t>(r[x])])
        p.column_bottom[static_cast<std::size_t>(x)] = y;  // rows grow: the last is the lowest
  }
  return p;
}

EdgePair leading_edges(const BottomProfile& p, int w, int inset, SliceGrid grid) {
  if (w < 1) throw Error("leading edges", "slice width must be at least 1 px");
  EdgePair out;
  const int width = static_cast<int>(p.column_bottom.size());
  int first = -1, last = -1;
  for (int x = 0; x < width; ++x)
    if (p.column_bottom[static_cast<std::size_t>(x)] >= 0) {
      if (first < 0) first = x;
      last = x;
    }
  if (first < 0) return out;
  // Slices as column ranges, from the left and from the right; only those holding droplet.
  struct Slice {
    int x0, x1, bottom;
  };
  std::vector<Slice> from_left, from_right;
  if (grid == SliceGrid::Fixed) {
    for (int k = first / w; k * w <= last; ++k) {
      const int x0 = k * w, x1 = std::min(width, x0 + w) - 1, b = p.bottom(x0, x1);
      if (b >= 0) from_left.push_back({x0, x1, b});
    }
    from_right.assign(from_left.rbegin(), from_left.rend());
  } else {
    for (int x0 = first; x0 <= last; x0 += w)
      if (const int b = p.bottom(x0, x0 + w - 1); b >= 0) from_left.push_back({x0, x0 + w - 1, b});
    for (int x1 = last; x1 >= first; x1 -= w)
      if (const int b = p.bottom(x1 - w + 1, x1); b >= 0) from_right.push_back({x1 - w + 1, x1, b});
  }
  const int n = static_cast<int>(std::min(from_left.size(), from_right.size()));
  const int use = std::max(0, inset);
  if (2 * use + 1 > n) {
    // Too narrow for the inset from both sides: both edges are the middle slice.
    out.narrow = true;
    const int mid = (first + last) / 2, x0 = mid - (w - 1) / 2, x1 = x0 + w - 1;
    int b = p.bottom(x0, x1);
    if (b < 0) b = p.column_bottom[static_cast<std::size_t>(first)];
    out.left = out.right = {{0.5 * (x0 + x1), static_cast<double>(b)}, std::max(0, x0) / w};
    return out;
  }
  const Slice& l = from_left[static_cast<std::size_t>(use)];
  const Slice& r = from_right[static_cast<std::size_t>(use)];
  out.left = {{0.5 * (l.x0 + l.x1), static_cast<double>(l.bottom)}, l.x0 / w};
  out.right = {{0.5 * (r.x0 + r.x1), static_cast<double>(r.bottom)}, r.x0 / w};
  return out;
}

}  // namespace gd
