#pragma once
// Light-particle detector: finds light discs of a known diameter — white tracers in the black
// bulk (front light) or transparent beads against a light background (back light) — and tells
// isolated particles from a dense light region (the droplet).
//
// A particle is a light disc bounded by its own rim: from its centre the intensity stays bright
// over the particle's bright core and then falls below an edge level, along (almost) every ray,
// at radii that agree with each other. That rules out an open light area (light water, the
// inside of the droplet): no fall along most rays. In back light a second kind of light region
// looks like a disc: the gap between dark particles, bright but bounded by the dark particles
// rather than by a rim of its own. A transparent particle's rim is a dark refraction ring, so
// wherever the particle borders something light (water, another light particle) a ray sees the
// intensity dip and rise again; a gap's rays fall into the dark particles and stay dark. In
// back light a particle must therefore show that dip on some of its rays.
//
// Every length is a multiple of the particle diameter d and every level a fraction of the
// local contrast, so the defaults carry over to any calibration and exposure.
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/settings.hpp"

namespace gd::tracking {

struct LightParticleParams {
  double diameter_px = 0.0;  // imaged particle diameter d (required)
  Lighting lighting = Lighting::Front;
  int rays = 32;  // directions sampled around each candidate
  // Diameter of the particle's bright core over d, as imaged: the intensity must stay above the
  // edge level out to 5/6 of the core radius. A transparent bead in back light is bright over
  // 0.6 d, the rest is its refraction rim (the `rateDiamTransBeadInside` of BeadTracking,
  // Lafaye de Micheaux et al. 2018); a front-lit white sphere of a few pixels is blurred to
  // about the same, its intensity falling over the outer fifth of its radius on each side.
  double core = 0.6;
  double rim_max = 0.6;  // the rim must be reached before rim_max·d
  // Edge level = I_centre − contrast·(I_centre − I_dark), I_dark the frame's dark level.
  double contrast = 0.25;
  double min_ray_fraction = 0.7;  // fraction of rays that must find the rim
  double max_rim_spread = 0.08;   // median absolute deviation of the rim radius, in d
  // Back light: fraction of rays on which the rim is a dip (the intensity rises again by
  // valley_rise·contrast span before 0.85 d).
  double min_valley_fraction = 0.1;
  double valley_rise = 0.1;
  double min_separation = 0.5;  // two detections are at least this many d apart
  // Isolated: less than this fraction of the annulus [0.75 d, 1.25 d] around the particle is
  // light (above the light threshold).
  double isolated_max_light = 0.35;
};

struct LightParticle {
  cv::Point2d centre;    // px, image coordinates
  double rim_radius_px;  // median radius where the rim was found
  double score;          // fraction of rays with a rim times the mean rim depth (0..1)
  bool isolated;
};

struct LightLevels {
  double dark = 0.0;   // typical intensity of dark material (Otsu's dark-class mean)
  double light = 0.0;  // intensity above which a pixel counts as light (Otsu's threshold)
};

// Dark level and light threshold of an image by Otsu's method (ROI pixels only when given).
LightLevels light_levels_otsu(const cv::Mat& grey, const cv::Mat& roi = {});

// Buffers reused from frame to frame (a video is many frames of one size).
struct LightParticleWorkspace {
  cv::Mat f, s, c, dil;
};

// `grey`: CV_8UC1, CV_16UC1 or CV_32FC1. `roi` (optional CV_8UC1): non-zero = analysed;
// candidates outside it are dropped.
std::vector<LightParticle> detect_light_particles(const cv::Mat& grey,
                                                  const LightParticleParams& params,
                                                  const LightLevels& levels,
                                                  const cv::Mat& roi = {});
// `candidates` (optional CV_8U): only centres where it is non-zero are tested, so a caller that
// knows where particles cannot be (the inside of the droplet) saves the work there.
std::vector<LightParticle> detect_light_particles(const cv::Mat& grey,
                                                  const LightParticleParams& params,
                                                  const LightLevels& levels, const cv::Mat& roi,
                                                  LightParticleWorkspace& workspace,
                                                  const cv::Mat& candidates = {});

}  // namespace gd::tracking
