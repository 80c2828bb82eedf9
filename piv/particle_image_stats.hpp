#pragma once
// What the frames say about the particle images, for the granular-aware warnings of `piv`
// (docs/piv.md, "Warnings"): the particle image diameter from the width of the image's
// autocorrelation peak, and the density from the count of local intensity maxima.
#include <opencv2/core/mat.hpp>

namespace gd::piv {

struct ParticleImageStats {
  double diameter_px = 0;  // e^-2 diameter of an equivalent Gaussian particle image
  double density_ppp = 0;  // particle images per pixel
};

// From one grey frame (8 or 16 bit); `mask` (may be empty) non-zero = left out of the count.
ParticleImageStats estimate_particle_images(const cv::Mat& frame, const cv::Mat& mask = {});

}  // namespace gd::piv
