#pragma once
// One instant of the bed as the camera sees it: the beads nearest the front wall (z = 0, the
// camera side), drawn farthest first so nearer beads occlude them (painter's order; ties by
// id), over the bed behind them and the container's frame outside it. The image is cut into
// bands of rows drawn in parallel; each pixel sees the same operations in the same order
// whatever the thread count, so images are bit-identical across thread counts.
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/bead_drawing.hpp"
#include "sim/render/camera.hpp"

namespace gd::sim::render {

// Which beads are white tracers: exactly round(fraction · bulk count) of the bulk beads, those
// with the lowest hash of (seed, id) — chosen once per run, so tracers persist between frames.
std::vector<BeadKind> assign_kinds(const std::vector<std::int32_t>& type, int droplet_type,
                                   double tracer_fraction, std::uint64_t seed);

class FrameRenderer {
 public:
  // radius [m] and kinds in id order.
  FrameRenderer(const CameraSettings& c, const Box& box, std::vector<double> radius,
                std::vector<BeadKind> kinds);
  const CameraView& view() const { return view_; }
  const std::vector<BeadKind>& kinds() const { return kinds_; }
  const std::vector<double>& radius() const { return radius_; }
  std::size_t particles() const { return kinds_.size(); }
  // The camera sees the beads whose centre lies within this depth of the front wall [m].
  double layer_depth() const { return layer_depth_m_; }

  // The image of one instant (CV_32F counts, before the sensor): xyz = container-frame
  // positions (3N, id order; NaN = skip), delta = container displacement δ(t) [m].
  void draw(cv::Mat& image, std::span<const double> xyz, double delta) const;
  // The id of the bead seen at each pixel (coverage ≥ 0.5), −1 for none (CV_32S).
  void ids(cv::Mat& id_image, std::span<const double> xyz, double delta) const;

 private:
  struct Item {
    float px, py, z;
    std::int32_t id;
  };
  // Fills items_ and band_ (scratch kept between calls: fresh memory costs page faults).
  void bin(std::span<const double> xyz, double delta) const;
  void background_rows(cv::Mat& image, int row0, int row1, double delta) const;
  CameraSettings cam_;
  CameraView view_;
  std::vector<double> radius_;
  std::vector<BeadKind> kinds_;
  std::vector<BeadSprites> sprites_;
  std::vector<std::uint16_t> sprite_of_;
  std::vector<float> col_inside_;  // per column: share of the pixel inside the container
  double layer_depth_m_ = 0;
  int max_reach_ = 0;
  static constexpr int kBand = 32;
  mutable std::vector<Item> items_;
  mutable std::vector<std::vector<std::int32_t>> band_;
};

}  // namespace gd::sim::render
