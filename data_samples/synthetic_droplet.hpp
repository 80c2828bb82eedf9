#pragma once
// Synthetic footage of a granular droplet with known leading edges (tracker tests, demo): white
// droplet particles packed inside a known shape, a black bulk with small specular highlights and 10
// % white tracers (Metzger et al., II.A; docs/architecture.md, Renderer), sensor noise.
//
// Split mode: two daughter discs whose S1 leading-edge points E_L, E_R follow the splitting
// angle law exactly, α(y_h) = k1·e^(−k2·y_h) + α_asym with α(0) = 180°: with the origin O
// midway between the initial edges, E = O + (∓X(y_h), y_h), X = y_h·tan(α/2), so each edge
// runs along a path that becomes the straight line through O at α_asym/2 from the vertical.
// A band joins the daughters and thins to nothing at the split frame; optionally each daughter
// splits again (two discs moving apart). Straight mode: a small disc (the D ≤ 10 mm case)
// sinks vertically and never splits. Empty mode: no droplet at all.
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/bead_drawing.hpp"
#include "core/frame_source.hpp"
#include "core/table_one.hpp"

namespace gd::samples {

struct DropletClipParams {
  enum class Mode { Split, Straight, Empty };  // Empty: bulk and tracers only
  Mode mode = Mode::Split;
  cv::Size size{512, 384};
  double mm_per_px = 0.39;
  double fps = 50.0;
  int frames = 160;
  // Particles (TABLE I sizes); their look and the sensor are core's (core/bead_drawing.hpp),
  // shared with the simulator's camera.
  double bulk_mm = 1e3 * table_one::kExperimentBulk.diameter_m;
  double droplet_mm = 1e3 * table_one::kExperimentDroplet.diameter_m;
  double tracer_fraction = 0.1;
  double bulk_area_fraction = 0.5;  // of the visible layer (hard spheres)
  gd::Appearance look = gd::Appearance::flat_discs();
  gd::SensorModel sensor{8.0, 0, 0};  // noise 8 counts, 8-bit; the seed is derived from `seed`
  // Motion.
  double alpha_asym_deg = 60.0, k2_per_mm = 0.08;  // k1 = 180° − α_asym
  double y_h_mm_per_frame = 0.5;
  double daughter_radius_mm = 9.0;
  int split_frame = 44;         // first frame without the band
  int second_split_frame = -1;  // first frame the granddaughters are apart (< 0: none)
  int second_split_start = -1;  // frame the daughters start to divide
  double straight_diameter_mm = 10.0;
  cv::Point2d origin_px{256.0, 100.0};  // O: bottom-centre of the initial droplet
  int slice_px = 5, inset = 2;          // the tracker's S1 settings, to place the edges
  bool anchored_slices = true;
  std::uint64_t seed = 7;
};

class SyntheticDropletClip {
 public:
  explicit SyntheticDropletClip(DropletClipParams p);
  const DropletClipParams& params() const { return p_; }

  cv::Mat render(int frame) const;      // CV_8U, deterministic
  cv::Mat truth_mask(int frame) const;  // the shape at pixel centres, CV_8U 0/255
  double y_h_mm(int frame) const;
  double alpha_deg(int frame) const;  // the law at y_h (split mode)
  cv::Point2d left_edge_px(int frame) const;
  cv::Point2d right_edge_px(int frame) const;
  double k1_deg() const { return 180.0 - p_.alpha_asym_deg; }
  // Centres of the white tracers visible in a frame (outside the droplet).
  std::vector<cv::Point2d> tracers(int frame) const;

 private:
  struct Disc {
    cv::Point2d c;
    double r;
  };
  struct Shape {
    std::vector<Disc> discs;
    cv::Rect2d band;  // empty: none
  };
  Shape shape(int frame) const;
  std::vector<cv::Point2d> bulk_positions(int frame) const;
  bool inside(const Shape& s, cv::Point2d p) const;
  double half_width_mm(double y_h) const;
  double edge_inset_px() const;
  DropletClipParams p_;
  std::vector<cv::Point2d> bulk_;
  std::vector<char> tracer_;
  std::vector<cv::Point2d> lattice_;  // droplet particle sites
};

// The clip as a FrameSource, rendered frame by frame (nothing is kept).
std::unique_ptr<gd::FrameSource> droplet_source(std::shared_ptr<const SyntheticDropletClip> clip);

// Writes the clip to a lossless video (FFV1 .avi) or PNG folder.
void write_clip(const SyntheticDropletClip& clip, const std::string& path, int frames = -1);

}  // namespace gd::samples
