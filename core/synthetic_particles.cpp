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

void splat_gaussian(cv::Mat& img, cv::Point2d c, double d, double peak) {
  // I(x, y) = peak * exp(-8 r^2 / d^2), i.e. sigma = d / 4; each pixel gets its area average.
  const double sigma = d / 4.0, k = 1.0 / (sigma * std::sqrt(2.0));
  const double norm = sigma * std::sqrt(M_PI / 2.0);
  const int reach = static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  const int x0 = std::max(0, static_cast<int>(std::floor(c.x)) - reach);
  const int x1 = std::min(img.cols - 1, static_cast<int>(std::floor(c.x)) + reach);
  const int y0 = std::max(0, static_cast<int>(std::floor(c.y)) - reach);
  const int y1 = std::min(img.rows - 1, static_cast<int>(std::floor(c.y)) + reach);
  if (x0 > x1 || y0 > y1) return;
  double wx[64], wy[64];
  const int nx = std::min(64, x1 - x0 + 1), ny = std::min(64, y1 - y0 + 1);
  // Pixel i covers [i - 0.5, i + 0.5] (pixel centres at integer coordinates).
  for (int i = 0; i < nx; ++i) {
    const double a = (x0 + i - 0.5 - c.x) * k, b = (x0 + i + 0.5 - c.x) * k;
    wx[i] = norm * (std::erf(b) - std::erf(a));
  }
  for (int j = 0; j < ny; ++j) {
    const double a = (y0 + j - 0.5 - c.y) * k, b = (y0 + j + 0.5 - c.y) * k;
    wy[j] = norm * (std::erf(b) - std::erf(a));
  }
  for (int j = 0; j < ny; ++j) {
    double* row = img.ptr<double>(y0 + j);
    for (int i = 0; i < nx; ++i) row[x0 + i] += peak * wx[i] * wy[j];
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
