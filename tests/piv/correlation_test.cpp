// The correlation kernel against a direct sum, and the peak / subpixel / SNR estimators.
#include <cmath>
#include <random>

#include <opencv2/core.hpp>

#include "piv/correlation_peak.hpp"
#include "piv/fft_correlator.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv {
namespace {

cv::Mat random_image(int w, int h, unsigned seed) {
  cv::Mat m(h, w, CV_32F);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(0.0f, 255.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<float>(y, x) = d(rng);
  return m;
}

// MATPIV's R = xcorrf2(A − mean, B − mean) / (N·N·std_A·std_B), written out as a sum.
double direct(const cv::Mat& a, int xa, int ya, const cv::Mat& b, int xb, int yb, int n, int sx,
              int sy, bool circular) {
  auto stats = [n](const cv::Mat& m, int x, int y) {
    double s = 0, s2 = 0;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        s += m.at<float>(y + r, x + c), s2 += std::pow(m.at<float>(y + r, x + c), 2);
    const double mean = s / (n * n);
    return std::pair{mean, std::sqrt((s2 - s * mean) / (n * n - 1.0))};
  };
  const auto [ma, sa] = stats(a, xa, ya);
  const auto [mb, sb] = stats(b, xb, yb);
  double acc = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      int r2 = r + sy, c2 = c + sx;
      if (circular) {
        r2 = ((r2 % n) + n) % n;
        c2 = ((c2 % n) + n) % n;
      } else if (r2 < 0 || c2 < 0 || r2 >= n || c2 >= n) {
        continue;
      }
      acc += (a.at<float>(ya + r, xa + c) - ma) * (b.at<float>(yb + r2, xb + c2) - mb);
    }
  return acc / (n * n * sa * sb);
}

TEST(FftCorrelator, FftFriendlySizes) {
  EXPECT_EQ(fft_friendly_size(96), 96);
  EXPECT_EQ(fft_friendly_size(97), 100);
  EXPECT_EQ(fft_friendly_size(49), 50);
  EXPECT_EQ(fft_friendly_size(7), 8);
  EXPECT_EQ(FftCorrelator(64, CorrelationMode::Linear).padded(), 96);
  EXPECT_EQ(FftCorrelator(32, CorrelationMode::Linear).padded(), 48);
  EXPECT_EQ(FftCorrelator(32, CorrelationMode::Circular).padded(), 32);
}

// Every lag the peak search and the SNR read equals the zero-padded linear correlation that
// MATPIV computes with its 2N padding, for even and odd window sizes.
TEST(FftCorrelator, MatchesDirectLinearCorrelationOnAllReadLags) {
  const cv::Mat a = random_image(80, 80, 1), b = random_image(80, 80, 2);
  for (int n : {8, 16, 21, 32}) {
    FftCorrelator c(n, CorrelationMode::Linear);
    auto ws = c.workspace();
    const double sa = c.load(ws, 0, a, 5, 7), sb = c.load(ws, 1, b, 9, 3);
    c.correlate(ws, sa, sb);
    double worst = 0;
    for (int sy = c.snr_lag_min(); sy <= c.snr_lag_max(); ++sy)
      for (int sx = c.snr_lag_min(); sx <= c.snr_lag_max(); ++sx)
        worst = std::max(
            worst, std::abs(c.value(ws, sx, sy) - direct(a, 5, 7, b, 9, 3, n, sx, sy, false)));
    EXPECT_LT(worst, 2e-5) << "n = " << n;
  }
}

TEST(FftCorrelator, MatchesDirectCircularCorrelation) {
  const cv::Mat a = random_image(40, 40, 3), b = random_image(40, 40, 4);
  FftCorrelator c(16, CorrelationMode::Circular);
  auto ws = c.workspace();
  const double sa = c.load(ws, 0, a, 2, 2), sb = c.load(ws, 1, b, 4, 1);
  c.correlate(ws, sa, sb);
  for (int sy = c.snr_lag_min(); sy <= c.snr_lag_max(); ++sy)
    for (int sx = c.snr_lag_min(); sx <= c.snr_lag_max(); ++sx)
      EXPECT_NEAR(c.value(ws, sx, sy), direct(a, 2, 2, b, 4, 1, 16, sx, sy, true), 2e-5);
}

TEST(FftCorrelator, IdenticalWindowsPeakAtZeroWithHeightNearOne) {
  const cv::Mat a = random_image(64, 64, 5);
  FftCorrelator c(32, CorrelationMode::Linear);
  auto ws = c.workspace();
  const double s = c.load(ws, 0, a, 10, 10);
  c.load(ws, 1, a, 10, 10);
  c.correlate(ws, s, s);
  const CorrelationPeak pk = find_peak(c, ws, {});
  ASSERT_TRUE(pk.found);
  EXPECT_EQ(pk.ix, 0);
  EXPECT_EQ(pk.iy, 0);
  EXPECT_NEAR(pk.dx, 0.0, 1e-6);
  // MATLAB's std is N−1 normalised: the autocorrelation peak is (N² − 1)/N².
  EXPECT_NEAR(pk.height, (32.0 * 32 - 1) / (32.0 * 32), 1e-5);
  EXPECT_GT(pk.snr, 2.0);
}

TEST(FftCorrelator, IntegerShiftIsFoundWithSign) {
  const cv::Mat img = random_image(128, 128, 6);
  FftCorrelator c(32, CorrelationMode::Linear);
  auto ws = c.workspace();
  // B's window sits 5 px right and 3 px up of A's: B shows A's content at lag (−5, +3).
  const double sa = c.load(ws, 0, img, 40, 40), sb = c.load(ws, 1, img, 45, 37);
  c.correlate(ws, sa, sb);
  const CorrelationPeak pk = find_peak(c, ws, {});
  EXPECT_EQ(pk.ix, -5);
  EXPECT_EQ(pk.iy, 3);
}

TEST(FftCorrelator, BlankWindowHasZeroDeviation) {
  cv::Mat flat(64, 64, CV_32F, cv::Scalar(77.0f));
  FftCorrelator c(32, CorrelationMode::Linear);
  auto ws = c.workspace();
  EXPECT_EQ(c.load(ws, 0, flat, 0, 0), 0.0);
  cv::Mat big(64, 64, CV_32F, cv::Scalar(65535.0f));
  EXPECT_EQ(c.load(ws, 0, big, 3, 3), 0.0);
}

TEST(Subpixel, GaussianIsExactOnGaussianSamples) {
  for (double x0 : {-0.45, -0.2, 0.0, 0.13, 0.49}) {
    auto g = [x0](double x) { return std::exp(-(x - x0) * (x - x0) / (2 * 0.8 * 0.8)); };
    EXPECT_NEAR(subpixel_offset(g(-1), g(0), g(1), SubpixelMethod::Gaussian), x0, 1e-12);
  }
}

TEST(Subpixel, ParabolicIsExactOnParabolaAndCentroidIsMatpivs) {
  auto p = [](double x) { return 5.0 - (x - 0.3) * (x - 0.3); };
  EXPECT_NEAR(subpixel_offset(p(-1), p(0), p(1), SubpixelMethod::Parabolic), 0.3, 1e-12);
  // MATPIV intpeak method 1: ((x−1)L + xC + (x+1)R)/(L + C + R) − x.
  EXPECT_NEAR(subpixel_offset(1.0, 2.0, 3.0, SubpixelMethod::Centroid), 2.0 / 6.0, 1e-12);
  // Non-positive neighbours: the Gaussian falls back to the centroid instead of log(<=0).
  EXPECT_NEAR(subpixel_offset(-0.1, 1.0, 0.5, SubpixelMethod::Gaussian), 0.6 / 1.4, 1e-12);
  EXPECT_EQ(subpixel_offset(1.0, 1.0, 1.0, SubpixelMethod::None), 0.0);
}

}  // namespace
}  // namespace gd::piv
