// Outlier tests, replacement, resampling between grids, averaging, pair selection, masks.
#include <cmath>

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "piv/field_average.hpp"
#include "piv/field_resample.hpp"
#include "piv/multipass.hpp"
#include "piv/nan_fill.hpp"
#include "piv/pair_stream.hpp"
#include "piv/piv_mask.hpp"
#include "piv/vector_filters.hpp"
#include "piv/window_grid.hpp"
#include "tests/piv/piv_test_helpers.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv {
namespace {

const double nan = std::nan("");

// A smooth 7x6 field with a little noise and one wild vector at (3, 2).
struct Grid {
  int nx = 7, ny = 6;
  std::vector<double> u, v;
  Grid() {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        u.push_back(1.0 + 0.1 * i + 0.01 * ((i * 7 + j * 3) % 5));
        v.push_back(-0.5 + 0.05 * j + 0.01 * ((i * 3 + j * 5) % 4));
      }
    u[2 * nx + 3] = 6.0;
  }
};

TEST(VectorFilters, LocalAndNormalisedMedianFindTheWildVectorOnly) {
  Grid g;
  for (const Rejects& r : {local_median_outliers(g.nx, g.ny, g.u, g.v, 3.0),
                           normalized_median_outliers(g.nx, g.ny, g.u, g.v, 2.0, 0.1)}) {
    int n = 0;
    for (char c : r) n += c;
    EXPECT_EQ(n, 1);
    EXPECT_TRUE(r[2 * g.nx + 3]);
  }
}

TEST(VectorFilters, GlobalFilterUsesMeanAndSigmaPerComponent) {
  std::vector<double> u(50, 1.0), v(50, 0.0);
  for (int i = 0; i < 50; ++i) u[i] += 0.01 * (i % 7), v[i] += 0.02 * (i % 3);
  u[10] = 9.0;
  v[20] = nan;  // missing vectors are skipped
  u[20] = nan;
  const Rejects r = global_outliers(u, v, 3.0);
  EXPECT_TRUE(r[10]);
  EXPECT_FALSE(r[20]);
  int n = 0;
  for (char c : r) n += c;
  EXPECT_EQ(n, 1);
}

TEST(VectorFilters, RemoveSetsNaN) {
  std::vector<double> u{1, 2, 3}, v{4, 5, 6};
  EXPECT_EQ(remove({0, 1, 0}, u, v), 1u);
  EXPECT_TRUE(std::isnan(u[1]) && std::isnan(v[1]));
  EXPECT_EQ(u[0], 1);
}

TEST(NanFill, FillsFromNeighboursMostSurroundedFirst) {
  // 3x3 of ones with the centre and a corner missing: the centre (7 present neighbours) is
  // filled first, then the corner.
  std::vector<double> u{nan, 1, 1, 1, nan, 1, 1, 1, 3}, v(9, 0.0);
  v[0] = nan;
  v[4] = nan;
  EXPECT_EQ(fill_missing(3, 3, u, v), 2u);
  EXPECT_NEAR(u[4], (6 * 1 + 3) / 7.0, 1e-12);
  EXPECT_NEAR(u[0], (1 + 1 + u[4]) / 3.0, 1e-12);
}

TEST(NanFill, FrozenVectorsStayAndAnIsolatedHoleWithoutNeighboursStays) {
  std::vector<double> u(4, nan), v(4, nan);
  EXPECT_EQ(fill_missing(2, 2, u, v), 0u);
  std::vector<double> u2{nan, 2, nan, 2}, v2{nan, 0, nan, 0};
  EXPECT_EQ(fill_missing(2, 2, u2, v2, {1, 0, 0, 0}), 1u);
  EXPECT_TRUE(std::isnan(u2[0]));
  EXPECT_EQ(u2[2], 2);
}

TEST(GridSampler, BilinearInsideConstantOutsideAndSkipsMissing) {
  const WindowGrid g = make_grid({0, 0, 96, 64}, 32, 0.5);  // 5 x 3, centres 15.5 + 16 i
  ASSERT_EQ(g.nx, 5);
  ASSERT_EQ(g.ny, 3);
  std::vector<double> u(15), v(15);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i) u[j * 5 + i] = g.cx(i), v[j * 5 + i] = 2 * g.cy(j);
  GridSampler s(g, u, v);
  EXPECT_NEAR(s.at(40.0, 30.0).x, 40.0, 1e-12);
  EXPECT_NEAR(s.at(40.0, 30.0).y, 60.0, 1e-12);
  EXPECT_NEAR(s.at(-10.0, 100.0).x, g.cx(0), 1e-12);  // held constant beyond the centres
  EXPECT_NEAR(s.at(-10.0, 100.0).y, 2 * g.cy(2), 1e-12);
  u[1 * 5 + 1] = v[1 * 5 + 1] = nan;
  GridSampler s2(g, u, v);
  EXPECT_TRUE(std::isnan(s2.at(g.cx(1), g.cy(1)).x));
  EXPECT_TRUE(std::isfinite(s2.at(g.cx(1) + 4, g.cy(1)).x));
  cv::Mat dx, dy;
  GridSampler(g, std::vector<double>(15, 1.5), std::vector<double>(15, -2.0))
      .dense({96, 64}, dx, dy);
  EXPECT_FLOAT_EQ(dx.at<float>(10, 70), 1.5f);
  EXPECT_FLOAT_EQ(dy.at<float>(63, 0), -2.0f);
}

TEST(WindowGrid, MatpivLayoutAndErrors) {
  const WindowGrid g = make_grid({0, 0, 1280, 1024}, 32, 0.5);
  EXPECT_EQ(g.nx, 79);
  EXPECT_EQ(g.ny, 63);
  EXPECT_EQ(g.step, 16);
  EXPECT_DOUBLE_EQ(g.cx(0), 15.5);
  const WindowGrid r = make_grid({100, 50, 200, 100}, 64, 0.75);
  EXPECT_EQ(r.x0(1), 116);
  EXPECT_EQ(r.nx, (200 - 64) / 16 + 1);
  EXPECT_THROW(make_grid({0, 0, 60, 60}, 64, 0.5), Error);
  EXPECT_THROW(make_grid({0, 0, 100, 100}, 32, 1.0), Error);
  EXPECT_THROW(make_grid({0, 0, 100, 100}, 32, -0.1), Error);
}

VectorField small_field(double u, VectorFlag f) {
  VectorField vf({10.0, 20.0}, {5.0});
  for (std::size_t k = 0; k < 2; ++k) {
    vf.u[k] = has_value(f) ? u : nan;
    vf.v[k] = has_value(f) ? -u : nan;
    vf.snr[k] = 2.0;
    vf.peak[k] = 0.5;
    vf.flag[k] = f;
  }
  return vf;
}

TEST(FieldAverage, ValidBeatsReplacedAndFlagsCombine) {
  std::vector<VectorField> fs{small_field(1.0, VectorFlag::Valid),
                              small_field(2.0, VectorFlag::Replaced),
                              small_field(3.0, VectorFlag::Valid)};
  fs[1].flag[1] = VectorFlag::Valid;
  fs[0].frame_a = 0;
  fs[2].frame_b = 15;
  const VectorField a = average_fields(fs);
  EXPECT_DOUBLE_EQ(a.u[0], 2.0);  // (1 + 3) / 2, the replaced one left out
  EXPECT_DOUBLE_EQ(a.u[1], 2.0);  // (1 + 2 + 3) / 3
  EXPECT_EQ(a.flag[0], VectorFlag::Valid);
  EXPECT_EQ(a.averaged, 3);
  EXPECT_EQ(a.frame_b, 15);
  std::vector<VectorField> gs{small_field(0, VectorFlag::Masked),
                              small_field(0, VectorFlag::Masked)};
  EXPECT_EQ(average_fields(gs).flag[0], VectorFlag::Masked);
  std::vector<VectorField> hs{small_field(0, VectorFlag::Masked),
                              small_field(0, VectorFlag::Failed)};
  EXPECT_EQ(average_fields(hs).flag[0], VectorFlag::Failed);
  std::vector<VectorField> rs{small_field(4, VectorFlag::Replaced),
                              small_field(0, VectorFlag::Failed)};
  EXPECT_EQ(average_fields(rs).flag[0], VectorFlag::Replaced);
  EXPECT_DOUBLE_EQ(average_fields(rs).u[0], 4.0);
}

// A source of blank numbered frames, so selection can be checked without files.
class CountingSource final : public FrameSource {
 public:
  explicit CountingSource(long n) : FrameSource("counting", 50.0), n_(n) {
    size_ = {8, 8};
    depth_ = CV_8U;
  }
  std::optional<Frame> next() override {
    if (i_ >= n_) return std::nullopt;
    Frame f;
    f.image = cv::Mat(8, 8, CV_8U, cv::Scalar(static_cast<int>(i_ % 256)));
    f.index = i_++;
    return f;
  }
  Frame at(long) override { throw Error("counting", "no random access"); }
  long size() const override { return n_; }
  bool random_access() const override { return false; }

 private:
  long n_, i_ = 0;
};

std::vector<std::pair<long, long>> pairs_of(long n, PairSelection s) {
  CountingSource src(n);
  PairStream ps(src, s);
  std::vector<std::pair<long, long>> out;
  while (auto p = ps.next()) out.emplace_back(p->a.index, p->b.index);
  EXPECT_EQ(static_cast<long>(out.size()), ps.expected_pairs());
  return out;
}

TEST(PairStream, GapStrideFirstAndLimit) {
  using P = std::vector<std::pair<long, long>>;
  EXPECT_EQ(pairs_of(4, {}), (P{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_EQ(pairs_of(16, {0, 5, 1, -1}), (P{{0, 5}, {5, 10}, {10, 15}}));  // phase-locked
  EXPECT_EQ(pairs_of(6, {0, 1, 2, -1}), (P{{0, 2}, {1, 3}, {2, 4}, {3, 5}}));
  EXPECT_EQ(pairs_of(10, {3, 2, 1, 2}), (P{{3, 5}, {5, 7}}));
  EXPECT_EQ(pairs_of(1, {}), P{});
  CountingSource src(5);
  EXPECT_THROW(PairStream(src, {0, 0, 1, -1}), Error);
  EXPECT_THROW(PairStream(src, {0, 1, 0, -1}), Error);
  EXPECT_EQ((PairSelection{0, 5, 2, -1}.separation()), 10);
}

TEST(PivMask, PolygonRoiAndParsing) {
  cv::Mat m;
  add_polygon(m, {40, 30}, parse_polygon("10,5;30,5;30,20;10,20", "--mask-polygon"));
  EXPECT_EQ(m.at<std::uint8_t>(12, 20), 255);
  EXPECT_EQ(m.at<std::uint8_t>(2, 2), 0);
  EXPECT_THROW(parse_polygon("1,2;3,4", "--mask-polygon"), Error);
  EXPECT_THROW(parse_polygon("1,2;3;4,5", "--mask-polygon"), Error);
  EXPECT_EQ(parse_roi("1,2,30,20", {40, 30}, "--roi"), cv::Rect(1, 2, 30, 20));
  EXPECT_THROW(parse_roi("1,2,40,20", {40, 30}, "--roi"), Error);
  EXPECT_THROW(parse_roi("1,2,30", {40, 30}, "--roi"), Error);
}

// A blank region (the freeboard above a bed: background and sensor noise, no particles) is
// flagged no-signal instead of measured from noise or filled from its neighbours; the textured
// part is measured as before, and with the criterion off the blank windows get vectors again.
TEST(NoSignal, BlankWindowsAreFlaggedNotFilled) {
  const cv::Point2d shift(2.3, 1.7);
  for (const std::uint64_t seed : {41u, 42u, 43u})
    for (const double noise : {2.0, 6.0}) {
      ParticleImageParams pp = test::default_particles({256, 256}, seed);
      pp.noise_sigma = noise;
      test::Pair pr = test::make_pair_images(pp, [&](cv::Point2d) { return shift; });
      // Rows above 100: background and noise only, as a freeboard.
      cv::Mat n(100, 256, CV_32F);
      cv::RNG rng(seed);
      for (cv::Mat* im : {&pr.a, &pr.b}) {
        rng.fill(n, cv::RNG::NORMAL, pp.background, noise);
        n.convertTo((*im)(cv::Rect(0, 0, 256, 100)), im->type());
      }
      PivSettings s = deformation_settings();
      s.windows = {64, 32};
      for (const double contrast : {s.no_signal_contrast, 0.0}) {
        s.no_signal_contrast = contrast;
        const PivEngine engine({256, 256}, s);
        const VectorField f = engine.process(pr.a, pr.b);
        const WindowGrid& g = engine.final_grid();
        int blank = 0, flagged = 0, textured = 0, good = 0;
        for (int j = 0; j < g.ny; ++j)
          for (int i = 0; i < g.nx; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
            if (g.y0(j) + g.size <= 100) {
              ++blank;
              flagged += f.flag[k] == VectorFlag::NoSignal && std::isnan(f.u[k]);
            } else if (g.y0(j) >= 100) {
              ++textured;
              good += f.flag[k] == VectorFlag::Valid && std::abs(f.u[k] - shift.x) < 0.1 &&
                      std::abs(f.v[k] - shift.y) < 0.1;
              EXPECT_NE(f.flag[k], VectorFlag::NoSignal) << "seed " << seed << " k " << k;
            }
          }
        ASSERT_GT(blank, 10);
        if (contrast > 0) {
          EXPECT_EQ(flagged, blank) << "seed " << seed << " noise " << noise;
        } else {
          EXPECT_EQ(flagged, 0) << "seed " << seed << " noise " << noise;
        }
        EXPECT_GE(good, textured - 1)
            << "seed " << seed << " noise " << noise << " contrast " << contrast;
      }
    }
}

}  // namespace
}  // namespace gd::piv
