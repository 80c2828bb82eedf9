// The zone's speed (tracking/zone_speed_map.hpp): mm/s through the calibration, irregular grids
// refused, the time average over the fields where a vector has a value, and bilinear pixels.
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/zone_speed_map.hpp"

namespace {

using namespace gd::tracking;
using gd::piv::VectorField;
using gd::piv::VectorFlag;

VectorField field(int nx, int ny, double step, std::mt19937& rng) {
  std::vector<double> x, y;
  for (int i = 0; i < nx; ++i) x.push_back(7.5 + step * i);
  for (int j = 0; j < ny; ++j) y.push_back(7.5 + step * j);
  VectorField f(x, y);
  std::uniform_real_distribution<double> d(-2, 2);
  for (std::size_t k = 0; k < f.size(); ++k) {
    f.flag[k] = static_cast<VectorFlag>(rng() % 4);
    const bool value = gd::piv::has_value(f.flag[k]);
    f.u[k] = value ? d(rng) : VectorField::kNaN;
    f.v[k] = value ? d(rng) : VectorField::kNaN;
  }
  return f;
}

TEST(ZoneSpeedMap, SpeedThroughTheCalibrationOnlyWhereVectorsHaveValues) {
  std::mt19937 rng(3);
  gd::Calibration cal;
  cal.mm_per_px = 0.25;
  cal.fps = 40;
  for (int n : {2, 5, 9}) {
    const VectorField f = field(n, n + 1, 16, rng);
    const SpeedGrid g = speed_grid(f, cal, "f.h5");
    EXPECT_DOUBLE_EQ(g.dx, 16);
    for (int j = 0; j < f.ny(); ++j)
      for (int i = 0; i < f.nx(); ++i) {
        const std::size_t k = f.index(i, j);
        const double s = g.speed.at<double>(j, i);
        if (gd::piv::has_value(f.flag[k]))
          EXPECT_NEAR(s, std::hypot(f.u[k], f.v[k]) * 10.0, 1e-12);
        else
          EXPECT_TRUE(std::isnan(s));
      }
  }
  VectorField bad = field(4, 4, 16, rng);
  bad.x[2] += 3;  // not a regular grid
  EXPECT_THROW(speed_grid(bad, cal, "f.h5"), gd::Error);
  EXPECT_THROW(speed_grid(field(1, 4, 16, rng), cal, "f.h5"), gd::Error);
}

TEST(ZoneSpeedMap, TimeAverageOverTheFieldsWithAValue) {
  std::mt19937 rng(5);
  gd::Calibration cal;
  cal.mm_per_px = 1;
  cal.fps = 1;
  std::vector<SpeedGrid> grids;
  for (int k = 0; k < 6; ++k) grids.push_back(speed_grid(field(4, 3, 8, rng), cal, "f.h5"));
  for (int n : {1, 3, 5})
    for (std::size_t k = 0; k < grids.size(); ++k) {
      const SpeedGrid s = smooth_in_time(grids, k, n);
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4; ++i) {
          double sum = 0;
          int count = 0;
          const long lo = std::max(0L, static_cast<long>(k) - n / 2);
          const long hi = std::min(5L, static_cast<long>(k) + n / 2);
          for (long q = lo; q <= hi; ++q)
            if (const double v = grids[q].speed.at<double>(j, i); std::isfinite(v)) {
              sum += v;
              ++count;
            }
          const double got = s.speed.at<double>(j, i);
          if (n == 1) {
            const double own = grids[k].speed.at<double>(j, i);
            EXPECT_TRUE(std::isnan(own) ? std::isnan(got) : got == own);
          } else if (count == 0) {
            EXPECT_TRUE(std::isnan(got));
          } else {
            EXPECT_NEAR(got, sum / count, 1e-12) << "n " << n << " field " << k;
          }
        }
    }
}

TEST(ZoneSpeedMap, PixelsAreBilinearBetweenVectorCentres) {
  // A speed linear in x and y is reproduced at every pixel of the hull (to the 1/32 pixel
  // steps of OpenCV's interpolation tables).
  for (double step : {8.0, 16.0, 32.0}) {
    SpeedGrid g;
    for (int i = 0; i < 6; ++i) g.x.push_back(10.5 + step * i);
    for (int j = 0; j < 5; ++j) g.y.push_back(3.0 + step * j);
    g.dx = g.dy = step;
    g.speed.create(5, 6, CV_64F);
    auto truth = [](double x, double y) { return 2.0 + 0.05 * x + 0.02 * y; };
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 6; ++i) g.speed.at<double>(j, i) = truth(g.x[i], g.y[j]);
    const SpeedMap m = interpolate_speed(g);
    EXPECT_EQ(m.origin.x, 11);
    EXPECT_EQ(m.origin.y, 3);
    EXPECT_EQ(m.speed.cols, static_cast<int>(std::floor(g.x.back())) - 11 + 1);
    for (int r = 0; r < m.speed.rows; ++r)
      for (int c = 0; c < m.speed.cols; ++c)
        EXPECT_NEAR(m.speed.at<float>(r, c), truth(m.origin.x + c, m.origin.y + r),
                    0.05 * step / 32 + 1e-4);
  }
}

}  // namespace
