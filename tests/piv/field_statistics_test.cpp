// `--average all`: the streamed mean and RMS (piv/field_statistics.hpp) equal the two-pass
// statistics of the same fields, and on a synthetic sequence whose shift alternates around a
// known mean with a known amplitude, `piv --average all` recovers both (HDF5 mean/, rms/).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "core/output_set.hpp"
#include "piv/field_reader.hpp"
#include "piv/field_statistics.hpp"
#include "piv/piv_job.hpp"
#include "tests/piv/csv_table.hpp"
#include "tests/piv/piv_test_helpers.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv {
namespace {

TEST(FieldStatistics, EqualsTwoPassStatistics) {
  for (const auto& [nx, ny, nt, seed] :
       {std::tuple{5, 4, 1, 1u}, std::tuple{12, 9, 7, 2u}, std::tuple{3, 17, 40, 3u}}) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> x, y;
    for (int i = 0; i < nx; ++i) x.push_back(15.5 + 16 * i);
    for (int j = 0; j < ny; ++j) y.push_back(15.5 + 16 * j);
    std::vector<VectorField> fields;
    FieldStatistics stats;
    for (int t = 0; t < nt; ++t) {
      VectorField f(x, y);
      f.frame_a = 2 * t;
      f.frame_b = 2 * t + 1;
      for (std::size_t k = 0; k < f.size(); ++k) {
        const unsigned r = rng() % 10;
        f.flag[k] = r == 0 ? VectorFlag::Failed : r == 1 ? VectorFlag::Replaced : VectorFlag::Valid;
        if (k == 0) f.flag[k] = VectorFlag::Masked;  // masked throughout
        if (!has_value(f.flag[k])) continue;
        f.u[k] = 1e3 + 2.0 * noise(rng);  // a large mean: Welford must not lose the spread
        f.v[k] = -0.5 + 0.1 * noise(rng);
        f.snr[k] = 2 + std::abs(noise(rng));
        f.peak[k] = 0.5;
        f.u_sigma[k] = f.v_sigma[k] = 0.02;
      }
      stats.add(f);
      fields.push_back(std::move(f));
    }
    const FieldMoments m = stats.result();
    EXPECT_EQ(stats.fields(), nt);
    EXPECT_EQ(m.mean.frame_a, 0);
    EXPECT_EQ(m.mean.frame_b, 2 * nt - 1);
    EXPECT_EQ(m.mean.averaged, nt);
    EXPECT_EQ(m.mean.flag[0], VectorFlag::Masked);
    for (std::size_t k = 0; k < m.mean.size(); ++k) {
      double su = 0, sv = 0;
      int n = 0, valid = 0;
      for (const auto& f : fields)
        if (has_value(f.flag[k]))
          su += f.u[k], sv += f.v[k], ++n, valid += f.flag[k] == VectorFlag::Valid;
      EXPECT_EQ(m.samples[k], n);
      if (n == 0) {
        EXPECT_FALSE(has_value(m.mean.flag[k]));
        EXPECT_TRUE(std::isnan(m.mean.u[k]) && std::isnan(m.u_rms[k]));
        continue;
      }
      const double mu = su / n, mv = sv / n;
      double qu = 0, qv = 0;
      for (const auto& f : fields)
        if (has_value(f.flag[k]))
          qu += (f.u[k] - mu) * (f.u[k] - mu), qv += (f.v[k] - mv) * (f.v[k] - mv);
      EXPECT_NEAR(m.mean.u[k], mu, 1e-9);
      EXPECT_NEAR(m.mean.v[k], mv, 1e-12);
      EXPECT_NEAR(m.u_rms[k], std::sqrt(qu / n), 1e-9);
      EXPECT_NEAR(m.v_rms[k], std::sqrt(qv / n), 1e-12);
      EXPECT_NEAR(m.mean.u_sigma[k], 0.02 / std::sqrt(n), 1e-12);
      EXPECT_EQ(m.mean.flag[k], valid ? VectorFlag::Valid : VectorFlag::Replaced);
    }
  }
}

TEST(FieldStatistics, RefusesAnotherGridAndNothing) {
  FieldStatistics s;
  EXPECT_THROW((void)s.result(), Error);
  s.add(VectorField({1, 2}, {1, 2}));
  EXPECT_THROW(s.add(VectorField({1, 2, 3}, {1, 2})), Error);
}

// Frames whose shift alternates U + A, U − A, ...: every vector's mean is U and its
// fluctuation RMS is A (an even number of pairs), in u; v stays constant.
TEST(FieldStatistics, PivAverageAllRecoversMeanAndFluctuation) {
  for (const auto& [amplitude, seed] : {std::pair{0.5, 11u}, std::pair{1.25, 12u}}) {
    gd::test::TempDir d;
    const double U = 2.0, V = -1.0;
    ParticleImageGenerator g(test::default_particles({160, 128}, seed));
    const int pairs = 6;
    for (int k = 0; k <= pairs; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "img%03d.png", k);
      cv::imwrite((d / name).string(), g.render());
      const double u = U + (k % 2 ? -amplitude : amplitude);
      g.advance([=](cv::Point2d) { return cv::Point2d(u, V); });
    }
    PivJob job;
    job.inputs = {(d / "img%03d.png").string()};
    job.settings = deformation_settings();
    job.average_all = true;
    job.outputs = {(d / "f.h5").string()};
    job.quiet = true;
    const auto sum = run_piv_job(job, Provenance::for_tool("piv", 0, nullptr));
    EXPECT_EQ(sum.fields, pairs);
    const FieldSeries s = read_field_h5(d / "f.h5");
    ASSERT_EQ(s.fields.size(), static_cast<std::size_t>(pairs));
    ASSERT_TRUE(s.moments.has_value());
    const FieldMoments& m = *s.moments;
    EXPECT_EQ(m.mean.averaged, pairs);
    // Each vector within a PIV error or two of the truth; their median much closer.
    std::vector<double> mu, mv, ru, rv;
    for (std::size_t k = 0; k < m.mean.size(); ++k) {
      if (m.mean.flag[k] != VectorFlag::Valid || m.samples[k] != pairs) continue;
      mu.push_back(m.mean.u[k]);
      mv.push_back(m.mean.v[k]);
      ru.push_back(m.u_rms[k]);
      rv.push_back(m.v_rms[k]);
      EXPECT_NEAR(m.mean.u[k], U, 0.1) << k;
      EXPECT_NEAR(m.mean.v[k], V, 0.1) << k;
      EXPECT_NEAR(m.u_rms[k], amplitude, 0.1) << k;
      EXPECT_LT(m.v_rms[k], 0.1) << k;
    }
    EXPECT_GT(mu.size(), 0.8 * m.mean.size());
    EXPECT_NEAR(test::median(mu), U, 0.02);
    EXPECT_NEAR(test::median(mv), V, 0.02);
    EXPECT_NEAR(test::median(ru), amplitude, 0.02);
    EXPECT_LT(test::median(rv), 0.02);
  }
}

}  // namespace
}  // namespace gd::piv
