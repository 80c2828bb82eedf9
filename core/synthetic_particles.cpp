#include "core/synthetic_particles.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace gd {

ParticleImageGenerator::ParticleImageGenerator(const ParticleImageParams& p) : p_(p), rng_(p.seed) {
  if (p.size.width <= 0 || p.size.height <= 0)
    throw Error("synthetic", "image size must be positive");
  if (p.diameter_px <= 0 || p.density_ppp < 0)
    throw Error("synthetic", "diameter and density must be positive");
  const double w = p.size.width + 2.0 * p.margin_px, h = p.size.height + 2.0 * p.margin_px;
  const auto n = static_cast<std::size_t>(std::lround(p.density_ppp * w * h));
  std::uniform_real_distribution<double> ux(-p.margin_px, p.size.width + p.margin_px);
  std::uniform_real_distribution<double> uy(-p.margin_px, p.size.height + p.margin_px);
  std::normal_distribution<double> nd(1.0, p.diameter_jitter), np(1.0, p.peak_jitter);
  particles_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = ux(rng_), y = uy(rng_);
    particles_.push_back({{x, y},
                          p.diameter_px * std::clamp(nd(rng_), 0.5, 1.5),
                          p.peak * std::clamp(np(rng_), 0.3, 1.7)});
  }
}

cv::Mat ParticleImageGenerator::render() {
  cv::Mat acc(p_.size, CV_64F, cv::Scalar(p_.background));
  for (const auto& q : particles_) splat_gaussian(acc, q.pos, q.diameter, q.peak);
  if (p_.noise_sigma > 0) {
    std::normal_distribution<double> noise(0.0, p_.noise_sigma);
    for (int y = 0; y < acc.rows; ++y) {
      double* row = acc.ptr<double>(y);
      for (int x = 0; x < acc.cols; ++x) row[x] += noise(rng_);
    }
  }
  cv::Mat out;
  if (p_.depth == CV_16U)
    acc.convertTo(out, CV_16U, 257.0);  // saturating, like a sensor
  else
    acc.convertTo(out, CV_8U);
  return out;
}

void ParticleImageGenerator::advance(const DisplacementField& field) {
  for (auto& q : particles_) {
    const cv::Point2d d1 = field(q.pos);
    const cv::Point2d d2 = field(q.pos + 0.5 * d1);
    q.pos += d2;
  }
}

std::vector<cv::Mat> make_particle_clip(const ParticleImageParams& p, const DisplacementField& f,
                                        int n_frames) {
  ParticleImageGenerator g(p);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < n_frames; ++k) {
    if (k) g.advance(f);
    frames.push_back(g.render());
  }
  return frames;
}

}  // namespace gd
