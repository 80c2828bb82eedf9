// PIV on real recordings against published reference results (see each SOURCE.md).
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>

#include "core/frame_source.hpp"
#include "core/mat_file.hpp"
#include "piv/multipass.hpp"
#include "piv/piv_mask.hpp"
#include "tests/piv/csv_table.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv::test {
namespace {

// Pearson's correlation of two equally long series.
double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) ma += a[k], mb += b[k];
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(a.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    sab += (a[k] - ma) * (b[k] - mb);
    saa += (a[k] - ma) * (a[k] - ma);
    sbb += (b[k] - mb) * (b[k] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

cv::Mat read_grey(const std::filesystem::path& p) {
  auto src = open_frames(p.string());
  return src->next()->image;
}

// openpiv-exp1: OpenPIV's tutorial result (32 px windows, extended search) converted to image
// pixels as SOURCE.md says: u_px = 96.52 u, v_px = −96.52 v.
TEST(PivRealData, OpenPivExp1MedianMatchesReference) {
  GD_REQUIRE_REAL(dir, "piv/openpiv-exp1");
  const cv::Mat a = read_grey(dir / "exp1_001_a.bmp"), b = read_grey(dir / "exp1_001_b.bmp");
  PivEngine e(a.size(), PivSettings{});
  const VectorField f = e.process(a, b);
  std::vector<double> u, v;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (f.flag[k] == VectorFlag::Valid) u.push_back(f.u[k]), v.push_back(f.v[k]);
  std::vector<double> ru, rv;
  for (const auto& r : read_numbers((dir / "test_data.vec").string())) {
    ru.push_back(96.52 * r[2]);
    rv.push_back(-96.52 * r[3]);
  }
  ASSERT_EQ(ru.size(), 70u);
  const double mu = median(u), mv = median(v), rmu = median(ru), rmv = median(rv);
  std::printf("openpiv-exp1: ours median (%.3f, %.3f) px over %zu valid, reference (%.3f, %.3f)\n",
              mu, mv, u.size(), rmu, rmv);
  EXPECT_NEAR(mu, rmu, 0.15);
  EXPECT_NEAR(mv, rmv, 0.15);
  EXPECT_GT(u.size(), 0.9 * f.size());
}

// matpiv-demo/Demo1: MATPIV's own saved result for im00 -> im04 at 64 px, 50 % overlap.
TEST(PivRealData, MatpivDemo1AgreesWithMatpiv) {
  GD_REQUIRE_REAL(dir, "piv/matpiv-demo/Demo1");
  const cv::Mat a = read_grey(dir / "im00.bmp"), b = read_grey(dir / "im04.bmp");
  for (int variant = 0; variant < 3; ++variant) {
    const std::vector<int> windows = variant == 1 ? std::vector<int>{64, 64} : std::vector<int>{64};
    PivSettings s;
    s.windows = windows;
    // Variant 2: MATPIV's peak fit exactly (no overlap-weight correction).
    s.overlap_weight_correction = variant != 2;
    PivEngine e(a.size(), s);
    const VectorField f = e.process(a, b);
    const Table ref = read_csv((dir / "velocityfield_px.csv").string());
    ASSERT_EQ(ref.rows.size(), 182u);
    std::vector<double> ours, theirs;
    double d2 = 0;
    int n = 0, missing = 0;
    for (const auto& r : ref.rows) {
      // MATPIV's centres are 1-based ii + M/2 − 1; ours are the window's geometric centre,
      // 0.5 px further: the same window.
      const int i = static_cast<int>(std::lround((r[0] - 1 + 0.5 - f.x[0]) / (f.x[1] - f.x[0])));
      const int j = static_cast<int>(std::lround((r[1] - 1 + 0.5 - f.y[0]) / (f.y[1] - f.y[0])));
      ASSERT_TRUE(i >= 0 && j >= 0 && i < f.nx() && j < f.ny());
      const std::size_t k = f.index(i, j);
      if (!has_value(f.flag[k])) {
        ++missing;
        continue;
      }
      ours.push_back(f.u[k]);
      ours.push_back(f.v[k]);
      theirs.push_back(r[2]);
      theirs.push_back(r[3]);
      d2 += (f.u[k] - r[2]) * (f.u[k] - r[2]) + (f.v[k] - r[3]) * (f.v[k] - r[3]);
      ++n;
    }
    const double corr = correlation(ours, theirs), rms = std::sqrt(d2 / n);
    // SOURCE.md: the reference's Dt is nominal (a fit gave 0.0407 s, not 0.04 s), so a ~2 %
    // scale difference is expected; report the best-fit scale and the RMS left after it.
    double so = 0, st = 0;
    for (std::size_t q = 0; q < ours.size(); ++q)
      so += ours[q] * ours[q], st += ours[q] * theirs[q];
    const double scale = st / so;
    double r2 = 0;
    for (std::size_t q = 0; q < ours.size(); ++q) r2 += std::pow(scale * ours[q] - theirs[q], 2);
    std::printf("  best-fit scale reference/ours %.4f, RMS |difference| after it %.3f px\n", scale,
                std::sqrt(r2 / n));
    std::printf(
        "Demo1 windows %zu pass(es)%s: correlation %.4f, RMS |difference| %.3f px over "
        "%d vectors (%d without value)\n",
        windows.size(), variant == 2 ? ", MATPIV peak fit" : "", corr, rms, n, missing);
    EXPECT_GE(corr, 0.98);
    EXPECT_LE(rms, 0.3);
    EXPECT_EQ(missing, 0);
  }
}

// Lab-files issue item 2: MATPIV's own calibration and mask files as inputs. Demo1 through
// `--calibration worldco.mat --world-units cm --mask polymask.mat` in the MATPIV mode (integer
// offset, one 64 px pass; --no-replace: MATPIV saved its field unfiltered) against MATPIV's
// velocityfield.mat in world units (cm, cm/s; Dt 0.04 s, so fps 25 for the pair).
TEST(PivRealData, MatpivDemo1InWorldUnitsThroughWorldcoAndPolymask) {
  GD_REQUIRE_REAL(dir, "piv/matpiv-demo/Demo1");
  // (append, not operator+: GCC 12 warns falsely -Wrestrict on "'" + std::string.)
  const auto q = [](const std::filesystem::path& p) {
    std::string s(1, '\'');
    s.append(p.string()).push_back('\'');
    return s;
  };
  gd::test::TempDir tmp;
  const std::string piv = gd::test::tool("piv").string();
  const std::string pair =
      std::string(" ") + q(dir / "im00.bmp") + std::string(" ") + q(dir / "im04.bmp");
  const std::string files = std::string(" --calibration ") + q(dir / "worldco.mat") +
                            " --world-units cm" + std::string(" --mask ") + q(dir / "polymask.mat");
  const auto r = gd::test::run_command(
      piv + pair + files + " --fps 25 --offset integer --windows 64 --no-replace -q -o " +
      q(tmp / "f.mat"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MatReader ours(tmp / "f.mat"), ref(dir / "velocityfield.mat");
  const MatArray u = ours.read("u_mm_s"), v = ours.read("v_mm_s"), x = ours.read("x_mm"),
                 y = ours.read("y_mm");
  const MatArray ru = ref.read("u"), rv = ref.read("v"), rx = ref.read("x"), ry = ref.read("y");
  ASSERT_EQ(u.dims[0], ru.dims[0]);
  ASSERT_EQ(u.dims[1], ru.dims[1]);
  const std::size_t n = ru.numel();
  // The grid in world units: MATPIV's window centre is half a pixel before ours (ii + M/2 − 1,
  // 1-based), 0.068 cm in x and 0.046 cm in y through this map; nothing more.
  double dx = 0;
  for (std::size_t k = 0; k < n; ++k)
    dx = std::max(
        {dx, std::abs(x.data[k] / 10 - rx.data[k]), std::abs(y.data[k] / 10 - ry.data[k])});
  EXPECT_LT(dx, 0.08) << "cm";
  std::vector<double> a, b;
  double d2 = 0;
  int valid = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(u.data[k])) continue;  // flagged by the MATPIV filters, not replaced
    const double uc = u.data[k] / 10, vc = v.data[k] / 10;  // mm/s -> cm/s
    a.insert(a.end(), {uc, vc});
    b.insert(b.end(), {ru.data[k], rv.data[k]});
    d2 += (uc - ru.data[k]) * (uc - ru.data[k]) + (vc - rv.data[k]) * (vc - rv.data[k]);
    ++valid;
  }
  const double corr = correlation(a, b), rms = std::sqrt(d2 / valid);
  // The pixel test's bound (0.3 px) in cm/s through this map: 0.3 px × sqrt|det| × fps.
  const MatArray comap = MatReader(dir / "worldco.mat").read("comap");
  const double cm_per_px =
      std::sqrt(std::abs(comap.data[1] * comap.data[5] - comap.data[2] * comap.data[4]));
  std::printf(
      "Demo1 in world units: correlation %.4f, RMS |difference| %.3f cm/s over %d of %zu "
      "vectors (bound %.3f cm/s)\n",
      corr, rms, valid, n, 0.3 * cm_per_px * 25);
  EXPECT_GE(corr, 0.98);
  EXPECT_LE(rms, 0.3 * cm_per_px * 25);
  EXPECT_GE(valid, static_cast<int>(0.8 * static_cast<double>(n)));
  // polymask.mat is read as MATPIV's mask: maske.msk, 1 = masked (a strip at the right edge,
  // columns 457-470, clear of every window centre here, as MATPIV's field has no NaN).
  const cv::Mat mask = read_mask((dir / "polymask.mat").string(), {472, 488});
  EXPECT_EQ(cv::countNonZero(mask), 4637);
  EXPECT_EQ(cv::countNonZero(mask.colRange(0, 457)), 0);
  // A world map says its unit, and only piv takes one.
  const auto no_unit =
      gd::test::run_command(piv + pair + std::string(" --calibration ") + q(dir / "worldco.mat") +
                            std::string(" -q -o ") + q(tmp / "g.h5"));
  EXPECT_EQ(no_unit.exit_code, 2) << no_unit.err;
  EXPECT_NE(no_unit.err.find("--world-units"), std::string::npos) << no_unit.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "g.h5"));
  const auto track = gd::test::run_command(
      gd::test::tool("track").string() + std::string(" ") + q(dir / "im00.bmp") +
      std::string(" --calibration ") + q(dir / "worldco.mat") + std::string(" -o ") + q(tmp / "t"));
  EXPECT_NE(track.exit_code, 0);
  EXPECT_NE(track.err.find("only piv takes"), std::string::npos) << track.err;
}

}  // namespace
}  // namespace gd::piv::test
