#pragma once
// The Track currency (docs/architecture.md, Data currencies): per frame the leading edges (left,
// right) in px, the fragments and α; per repetition the α(y_h) fit, the leading-edge velocities and
// the split events. Everything here is small per frame, so a run over any length of video keeps
// only this.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "core/leading_edges.hpp"

namespace gd::tracking {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Why a frame's edges are not used (the number is the `edge_flag` column of edges.csv).
enum class EdgeFlag { Ok = 0, NoDroplet = 1, Jump = 2, Border = 3 };
const char* to_string(EdgeFlag f);

struct FrameRecord {
  long frame = 0;
  double t_s = kNaN;
  EdgePoint left, right;
  EdgeFlag flag = EdgeFlag::Ok;
  bool narrow = false;      // too few droplet slices for the full inset (a narrow droplet)
  double y_h_px = kNaN;     // mean vertical travel of both edges since the first frame (down > 0)
  double alpha_deg = kNaN;  // angle at the origin between the lines to the two edges
  int n_fragments = 0;      // droplet components this frame (all descendants of the droplet)
  double droplet_area_px = 0.0;
  int n_tracers = 0;  // isolated light particles found outside the droplet
  // The thinnest band holding a fragment's lobes together (tracking/droplet_bodies.hpp), px;
  // NaN while no fragment has two lobes, 0 once a fragment's lobes are apart.
  double band_px = kNaN;
  int band_fragment = -1;  // the fragment it belongs to
  bool usable() const { return flag == EdgeFlag::Ok && left.valid() && right.valid(); }
};

// α(y_h) = k1·exp(−k2·y_h) + α_asym (Metzger et al., II.A; Fig. 6a), y_h in mm.
struct FitResult {
  bool converged = false;
  std::string status;  // "converged" or why not
  double k1_deg = kNaN, k2_per_mm = kNaN, alpha_asym_deg = kNaN;
  double k1_se = kNaN, k2_se = kNaN, alpha_asym_se = kNaN;  // standard errors
  double r2 = kNaN, rmse_deg = kNaN;
  double y_min_mm = kNaN, y_max_mm = kNaN;  // the fitted range
  int points = 0, iterations = 0;
};

// Leading-edge velocities over a window (Fig. 7): vertical downward, horizontal outward, mm/s.
struct Velocities {
  bool valid = false;
  std::string status;
  double v_vert_mm_s = kNaN, v_hor_mm_s = kNaN;
  double v_vert_se = kNaN, v_hor_se = kNaN;
  double left_vx = kNaN, left_vy = kNaN, right_vx = kNaN, right_vy = kNaN;  // mm/s, image axes
  double alpha_velocity_deg = kNaN;  // 2·atan(v_hor / v_vert)
  long first_frame = -1, last_frame = -1;
  int points = 0;
};

struct SplitEvent {
  long frame = 0;  // first frame in which the parent is seen in pieces
  double time_s = kNaN;
  int parent = 0;
  std::vector<int> children;
  int generation = 1;  // generation of the children: 1 = first split, 2 = second, ...
  // First frame the parent's band was thinner than the settings' band criterion (10 droplet
  // diameters: the immobilized zone vanishes, Metzger et al., Fig. 3); -1: never measured so.
  long band_below_frame = -1;
  double band_below_time_s = kNaN;
};

struct FragmentInfo {
  int id = 0, parent = -1, generation = 0;
  long first_frame = 0, last_frame = 0;
  int merged_into = -1;  // when it joined another fragment
};

}  // namespace gd::tracking
