#pragma once
// How a bead of the lab's bed looks through the camera, and how it is drawn: the one drawing
// implementation behind every synthetic image of beads (data_samples' synthclip footage and the
// simulator's camera, sim/render/). See docs/rendering.md.
//
// A bead of image diameter d is a sphere seen head on: its body has a brightness `level` shaded
// by the light direction (Lambert, `shading` = 0 gives a flat disc), a small specular spot, and
// an edge that ramps over `edge_ramp_px` (the optics' blur; coverage 0.5 lies exactly on the
// sphere's outline, so the area with coverage >= 0.5 is the projected disc). Intensities are in
// 8-bit counts at full illumination; the sensor (expose) applies the illumination and noise.
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace gd {

struct BeadLook {
  double level = 0;      // body brightness [counts]
  double shading = 0;    // share of the body lit by Lambert's law (0: flat, 1: fully shaded)
  double highlight = 0;  // peak of the specular spot [counts]
  double highlight_offset = 0.2;  // spot centre towards the light (up-left), in diameters
  double highlight_size = 0.3;    // spot e^-2 diameter, in diameters
};

// The three kinds of bead in the bed (Metzger et al., II.A, TABLE I): black glass bulk, white
// glass tracers (10 % of the bulk, for PIV), white zirconia droplet particles.
enum class BeadKind : std::uint8_t { Bulk = 0, Tracer = 1, Droplet = 2 };

struct Appearance {
  double background = 15.0;  // what shows between the beads (the bed behind them)
  double wall = 90.0;        // what shows outside the container (its frame, the distributor)
  BeadLook bulk, tracer, droplet;
  double edge_ramp_px = 1.5;
  // Direction towards the light in image axes (x right, y down, z towards the camera).
  double light_x = -0.4, light_y = -0.4, light_z = 0.82;
  const BeadLook& look(BeadKind k) const {
    return k == BeadKind::Bulk ? bulk : k == BeadKind::Tracer ? tracer : droplet;
  }
  // Front light (the paper's set-up): shaded spheres, black bulk with a small bright spot.
  static Appearance front_light();
  // Back light: the light comes through the gaps; glass beads show a bright core ringed by a
  // dark rim (refraction), the zirconia droplet particles are opaque.
  static Appearance back_light();
  // synthclip's flat discs: bulk is only its highlight on the background.
  static Appearance flat_discs();
};

// One pixel of a bead: body value, additive highlight and coverage, for a pixel centre at
// (dx, dy) px from the bead centre.
struct BeadPixel {
  float body = 0, highlight = 0, alpha = 0;
};
BeadPixel bead_pixel(double dx, double dy, double diameter_px, const BeadLook& look,
                     const Appearance& a);

// Draws one bead into a CV_64F or CV_32F image, order-free: the image keeps the brighter of
// itself and the bead's body, then the highlight is added (synthclip's beads, which never
// occlude each other).
void draw_bead_max(cv::Mat& image, cv::Point2d centre, double diameter_px, const BeadLook& look,
                   const Appearance& a);

// Adds one Gaussian particle (I = peak·exp(−8 r²/d²), pixel-integrated) to a CV_64F image.
void splat_gaussian(cv::Mat& image64, cv::Point2d centre, double diameter, double peak);

// Pre-drawn beads of one diameter and look at 1/16 px centre phases, for drawing hundreds of
// thousands of beads per frame. Drawing is "over": nearer beads drawn later occlude farther
// ones, so callers draw in depth order.
class BeadSprites {
 public:
  static constexpr int kPhases = 16;
  BeadSprites(double diameter_px, const BeadLook& look, const Appearance& a);
  // Draws into rows [row0, row1) of a CV_32F image; ids (CV_32S, optional) receives `id` where
  // the bead's coverage is at least 0.5.
  void draw_over(cv::Mat& image, cv::Point2d centre, int row0, int row1) const;
  void mark_ids(cv::Mat& ids, cv::Point2d centre, int row0, int row1, std::int32_t id) const;
  int reach() const { return reach_; }  // the sprite spans centre ± reach px

 private:
  int reach_ = 0, side_ = 0;
  std::vector<float> value_, alpha_;  // per phase (py, px): side_² values
  const float* value(int px, int py) const;
  const float* alpha(int px, int py) const;
};

// The camera's sensor: illumination (a linear gradient), Gaussian read noise and quantisation.
struct SensorModel {
  double noise_sigma = 4.0;  // [8-bit counts]
  int depth = 0;             // CV_8U (0) or CV_16U (2): 16-bit scales counts by 257
  std::uint64_t seed = 1;
  // Illumination gain 1 + gradient·(u − 0.5), u running from 0 to 1 across the image along
  // the direction `gradient_angle_deg` (0: left to right, 90: top to bottom).
  double gradient = 0.0;
  double gradient_angle_deg = 90.0;
};

// The recorded frame of an exposure (CV_32F or CV_64F, counts): gain, noise, saturation. The
// noise of pixel (x, y) depends only on (seed, frame, x, y), so the result does not depend on
// how many threads compute it.
cv::Mat expose(const cv::Mat& exposure, const SensorModel& s, std::uint64_t frame);
// The same into `out`, reusing its buffer.
void expose(const cv::Mat& exposure, const SensorModel& s, std::uint64_t frame, cv::Mat& out);

}  // namespace gd
