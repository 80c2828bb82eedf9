// Derived fields (piv/derived_fields.hpp) against analytic fields whose central differences are
// exact (linear in x and y): solid-body rotation, pure shear, uniform expansion, on several grid
// sizes and spacings, in 1/frame and in 1/s, image axes and --y-up; NaN where a neighbour is
// missing.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "piv/derived_fields.hpp"

namespace gd::piv {
namespace {

using Flow = std::function<cv::Point2d(double x, double y)>;

VectorField sample(const Flow& flow, int nx, int ny, double step, double x0) {
  std::vector<double> x, y;
  for (int i = 0; i < nx; ++i) x.push_back(x0 + step * i);
  for (int j = 0; j < ny; ++j) y.push_back(x0 + 0.5 + step * j);
  VectorField f(x, y);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const cv::Point2d w = flow(x[i], y[j]);
      const std::size_t k = f.index(i, j);
      f.u[k] = w.x;
      f.v[k] = w.y;
      f.flag[k] = VectorFlag::Valid;
    }
  return f;
}

struct Case {
  const char* name;
  Flow flow;
  double vorticity, divergence, shear;  // in image axes, 1/frame
};

std::vector<Case> cases(double rate) {
  const double xc = 101.0, yc = 77.0;
  return {
      // u = −Ω(y − yc), v = Ω(x − xc): ω = 2Ω.
      {"rotation",
       [=](double x, double y) { return cv::Point2d(-rate * (y - yc), rate * (x - xc)); }, 2 * rate,
       0.0, 0.0},
      // u = γ (y − yc) + 1: ω = −γ, shear γ.
      {"shear", [=](double, double y) { return cv::Point2d(rate * (y - yc) + 1.0, -0.5); }, -rate,
       0.0, rate},
      // u = e (x − xc), v = e (y − yc): divergence 2e.
      {"expansion",
       [=](double x, double y) { return cv::Point2d(rate * (x - xc), rate * (y - yc)); }, 0.0,
       2 * rate, 0.0},
  };
}

TEST(DerivedFields, AnalyticFieldsOnSeveralGrids) {
  for (const auto& [nx, ny, step] : {std::tuple{3, 3, 16.0}, std::tuple{15, 11, 16.0},
                                     std::tuple{40, 7, 8.0}, std::tuple{9, 31, 32.0}})
    for (const double rate : {0.01, -0.03})
      for (const auto& c : cases(rate))
        for (const double fps : {0.0, 50.0})
          for (const bool y_up : {false, true}) {
            VectorField f = sample(c.flow, nx, ny, step, 15.5);
            f.calibration.fps = fps;
            f.calibration.mm_per_px = fps > 0 ? 0.39 : 0.0;
            f.calibration.y_up = y_up;
            const DerivedFields d = derive_fields(f);
            const double t = fps > 0 ? fps : 1.0, s = y_up ? -1.0 : 1.0;
            EXPECT_EQ(d.per_second, fps > 0);
            EXPECT_STREQ(gradient_units(f), fps > 0 ? "1/s" : "1/frame");
            for (int j = 0; j < ny; ++j)
              for (int i = 0; i < nx; ++i) {
                const std::size_t k = f.index(i, j);
                const bool border = i == 0 || j == 0 || i == nx - 1 || j == ny - 1;
                SCOPED_TRACE(std::string(c.name) + " " + std::to_string(nx) + "x" +
                             std::to_string(ny) + " i " + std::to_string(i) + " j " +
                             std::to_string(j) + " fps " + std::to_string(fps) +
                             (y_up ? " y-up" : ""));
                EXPECT_NEAR(d.speed[k], std::hypot(f.u[k], f.v[k]), 1e-12);
                if (fps > 0)
                  EXPECT_NEAR(d.speed_mm_s[k], d.speed[k] * 0.39 * fps, 1e-9);
                else
                  EXPECT_TRUE(std::isnan(d.speed_mm_s[k]));
                if (border) {
                  EXPECT_TRUE(std::isnan(d.vorticity[k]));
                  EXPECT_TRUE(std::isnan(d.divergence[k]));
                  EXPECT_TRUE(std::isnan(d.shear_strain[k]));
                  continue;
                }
                EXPECT_NEAR(d.vorticity[k], s * t * c.vorticity, 1e-9);
                EXPECT_NEAR(d.divergence[k], t * c.divergence, 1e-9);
                EXPECT_NEAR(d.shear_strain[k], s * t * c.shear, 1e-9);
              }
          }
}

// Vectors without a value (masked, failed) make every gradient that needs them NaN, and only
// those: the four direct neighbours and the vector itself.
TEST(DerivedFields, NanWhereANeighbourIsMissing) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    VectorField f = sample(cases(0.02)[0].flow, 12, 10, 16.0, 15.5);
    std::vector<bool> missing(f.size(), false);
    for (std::size_t k = 0; k < f.size(); ++k)
      if (rng() % 7 == 0) {
        missing[k] = true;
        f.flag[k] = rng() % 2 ? VectorFlag::Masked : VectorFlag::Failed;
        f.u[k] = f.v[k] = VectorField::kNaN;
      } else if (rng() % 5 == 0) {
        f.flag[k] = VectorFlag::Replaced;  // replaced vectors carry a value: they count
      }
    const DerivedFields d = derive_fields(f);
    for (int j = 1; j + 1 < f.ny(); ++j)
      for (int i = 1; i + 1 < f.nx(); ++i) {
        const std::size_t k = f.index(i, j);
        const bool gap = missing[k] || missing[f.index(i - 1, j)] || missing[f.index(i + 1, j)] ||
                         missing[f.index(i, j - 1)] || missing[f.index(i, j + 1)];
        EXPECT_EQ(std::isnan(d.vorticity[k]), gap) << i << "," << j;
        EXPECT_EQ(std::isnan(d.divergence[k]), gap);
        EXPECT_EQ(std::isnan(d.shear_strain[k]), gap);
        EXPECT_EQ(std::isnan(d.speed[k]), missing[k]);
        if (!gap) {
          EXPECT_NEAR(d.vorticity[k], 0.04, 1e-9);
        }
      }
  }
}

}  // namespace
}  // namespace gd::piv
