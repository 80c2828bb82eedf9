#pragma once
// Leading edges from the droplet's bottom profile (Metzger et al., SM S1): the image is cut
// into vertical slices (5 px wide); in each slice the lowest droplet pixel gives the bottom
// profile. For robustness the leading edge on each side is not the outermost slice holding
// droplet pixels but the one `inset` droplet slices inward from it.
//
// Two slice grids: `fixed` divides the image into slices from its left border, as the paper
// divides the bed, so an edge's x moves in steps of a slice and its distance from the
// outermost droplet pixel depends on where the grid happens to fall (±w/2); `anchored` starts
// the slices at the outermost droplet column on each side, so the edge is always the same
// distance inside the droplet and moves smoothly.
//
// The rule lives in core because both sides apply it: the tracker to footage (tracking/) and
// the renderer's ground truth to a simulation (sim/render/ground_truth.hpp), so the truth is the
// tracker's definition without the simulator depending on the analysis it is checked by.
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace gd {

// SM S1's parameters as the tools use them by default (tracking/settings.hpp takes them).
struct LeadingEdgeDefaults {
  static constexpr int kSlicePx = 5;         // vertical slices 5 px wide
  static constexpr int kInsetSlices = 2;     // edges taken this many slices inward
  static constexpr bool kAnchored = true;    // slices start at the outermost droplet column
  static constexpr double kMinAreaMm2 = 25;  // smaller light components are tracer clusters
};

// A point of the bottom profile taken as a leading edge (SM S1), image px.
struct EdgePoint {
  cv::Point2d px{std::numeric_limits<double>::quiet_NaN(),
                 std::numeric_limits<double>::quiet_NaN()};
  int slice = -1;  // index (first column / slice width) of the slice it was taken from
  bool valid() const { return slice >= 0; }
};

enum class SliceGrid { Anchored, Fixed };
const char* to_string(SliceGrid g);
SliceGrid slice_grid_from_string(const std::string& s);

struct BottomProfile {
  std::vector<int> column_bottom;  // per image column: lowest droplet row, −1 when none
  // Lowest droplet row in columns [x0, x1] (clipped), −1 when none.
  int bottom(int x0, int x1) const;
};

// Bottom profile of the pixels whose label is in `labels`, CV_32S label image.
BottomProfile bottom_profile(const cv::Mat& label_image, const std::vector<int>& labels);

struct EdgePair {
  EdgePoint left, right;
  bool narrow = false;  // fewer than 2·inset + 1 droplet slices: both edges are the middle one
};

// Each edge is the `inset`-th slice holding droplet pixels counted inward from the outermost
// one (a gap between daughters does not count); its point is the slice's centre column and
// lowest droplet row.
EdgePair leading_edges(const BottomProfile& profile, int slice_px, int inset, SliceGrid grid);

}  // namespace gd
