#include "core/synthetic_particles.hpp"

#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.hpp"

namespace {

TEST(SyntheticParticles, DensityAndDeterminism) {
  gd::ParticleImageParams p;
  p.size = {200, 100};
  p.margin_px = 0;
  p.density_ppp = 0.04;
  gd::ParticleImageGenerator a(p), b(p);
  EXPECT_EQ(a.particles().size(), 800u);
  cv::Mat ia = a.render(), ib = b.render();
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
}

TEST(SyntheticParticles, SubpixelCentroidIsExact) {
  cv::Mat img(32, 32, CV_64F, cv::Scalar(0));
  gd::splat_gaussian(img, {15.3, 12.8}, 3.0, 100.0);
  const cv::Moments m = cv::moments(img);
  EXPECT_NEAR(m.m10 / m.m00, 15.3, 1e-3);
  EXPECT_NEAR(m.m01 / m.m00, 12.8, 1e-3);
  // Total intensity = peak · 2πσ², σ = d/4.
  EXPECT_NEAR(m.m00, 100.0 * 2 * M_PI * (3.0 / 4) * (3.0 / 4), 1e-3);
}

TEST(SyntheticParticles, UniformFieldMovesEveryParticleExactly) {
  gd::ParticleImageParams p;
  gd::ParticleImageGenerator g(p);
  const auto before = g.particles();
  g.advance([](cv::Point2d) { return cv::Point2d(3.25, -1.5); });
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_DOUBLE_EQ(g.particles()[i].pos.x, before[i].pos.x + 3.25);
    EXPECT_DOUBLE_EQ(g.particles()[i].pos.y, before[i].pos.y - 1.5);
  }
}

}  // namespace
