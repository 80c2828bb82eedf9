#pragma once
// Synthetic particle images with a known displacement field, so CI has footage without any
// download: Gaussian particles on a dark background, each rendered at its exact (displaced)
// position by integrating its intensity over the pixel area — never by warping an image.
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/bead_drawing.hpp"  // splat_gaussian

namespace gd {

// Displacement in px per frame at an image position (x right, y down).
using DisplacementField = std::function<cv::Point2d(cv::Point2d)>;

struct ParticleImageParams {
  cv::Size size{256, 256};
  double diameter_px = 2.5;      // e^-2 intensity diameter
  double diameter_jitter = 0.1;  // relative standard deviation of the diameter
  double density_ppp = 0.03;     // particles per pixel
  double peak = 180.0;           // peak intensity, in 8-bit counts
  double peak_jitter = 0.2;      // relative standard deviation of the peak
  double background = 10.0;
  double noise_sigma = 2.0;  // Gaussian sensor noise, 8-bit counts
  int depth = 0;             // CV_8U (0) or CV_16U (2): 16-bit scales counts by 257
  int margin_px = 16;  // particles live in the image grown by this, so flow carries new ones in
  std::uint64_t seed = 1;
};

struct SyntheticParticle {
  cv::Point2d pos;
  double diameter;
  double peak;
};

class ParticleImageGenerator {
 public:
  explicit ParticleImageGenerator(const ParticleImageParams& p);

  // The image of the particles where they are now, with fresh sensor noise.
  cv::Mat render();
  // Moves every particle by the field: midpoint (RK2) step over one frame, so curved fields
  // (vortices) are followed closely; for uniform fields it is exact.
  void advance(const DisplacementField& field);
  const std::vector<SyntheticParticle>& particles() const { return particles_; }
  const ParticleImageParams& params() const { return p_; }

 private:
  ParticleImageParams p_;
  std::vector<SyntheticParticle> particles_;
  std::mt19937_64 rng_;
};

// Convenience: n frames, frame k+1 = frame k advanced by the field.
std::vector<cv::Mat> make_particle_clip(const ParticleImageParams& p, const DisplacementField& f,
                                        int n_frames);

}  // namespace gd
