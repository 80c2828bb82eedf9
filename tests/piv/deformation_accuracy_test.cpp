// The `piv` default (window deformation, docs/piv.md) on synthetic vortices and shifts, scored
// as bench/piv/accuracy scores it: against the exact displacement averaged over each final
// window. Seeds differ from the benchmark's (101, 202, 303), so nothing here was tuned on them.
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "data_samples/displacement_fields.hpp"
#include "piv/multipass.hpp"
#include "tests/piv/piv_test_helpers.hpp"

namespace gd::piv::test {
namespace {

const cv::Size kSize(512, 512);

// The per-pixel exact displacement, summed for window means (integral images).
struct WindowTruth {
  cv::Mat su, sv;  // CV_64F integral images of u, v
  WindowTruth(const DisplacementField& f, cv::Size size) {
    cv::Mat u(size, CV_64F), v(size, CV_64F);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const cv::Point2d t = central_truth(f, {double(x), double(y)});
        u.at<double>(y, x) = t.x;
        v.at<double>(y, x) = t.y;
      }
    cv::integral(u, su, CV_64F);
    cv::integral(v, sv, CV_64F);
  }
  // Mean over the n x n window with top-left pixel (x0, y0).
  cv::Point2d mean(int x0, int y0, int n) const {
    auto box = [&](const cv::Mat& s) {
      return (s.at<double>(y0 + n, x0 + n) - s.at<double>(y0, x0 + n) - s.at<double>(y0 + n, x0) +
              s.at<double>(y0, x0)) /
             (static_cast<double>(n) * n);
    };
    return {box(su), box(sv)};
  }
};

struct Score {
  double rms = 0;       // of |error| over vectors with a value
  double coverage = 0;  // fraction of components with |error| <= stated σ (valid vectors)
  double replaced = 0;  // fraction replaced
};

Score score(const PivEngine& e, const VectorField& f, const WindowTruth& t) {
  const WindowGrid& g = e.final_grid();
  double s2 = 0, covered = 0, stated = 0, replaced = 0;
  std::size_t n = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = f.index(i, j);
      if (!has_value(f.flag[k])) continue;
      const cv::Point2d m = t.mean(g.x0(i), g.y0(j), g.size);
      const double eu = f.u[k] - m.x, ev = f.v[k] - m.y;
      s2 += eu * eu + ev * ev;
      ++n;
      replaced += f.flag[k] == VectorFlag::Replaced;
      if (std::isfinite(f.u_sigma[k]) && std::isfinite(f.v_sigma[k])) {
        covered += (std::abs(eu) <= f.u_sigma[k]) + (std::abs(ev) <= f.v_sigma[k]);
        stated += 2;
      }
    }
  return {std::sqrt(s2 / n), stated > 0 ? covered / stated : 0.0, replaced / n};
}

samples::FieldSpec oseen(double peak_px, double core_px) {
  samples::FieldSpec s;
  s.kind = "vortex";
  s.core_px = core_px;
  // u_θ peaks at r = 1.1209 r_c with 0.63817 Γ / (2π r_c).
  s.circulation = peak_px * 2 * M_PI * core_px / 0.63817;
  s.shift = {0.6, 0.3};
  return s;
}

struct VortexCase {
  double peak, core, diameter, ppp;
  double bound;  // px; ~1.5x what the default measured over these seeds
};

// Lamb–Oseen vortices of 2–6 px peak and 40–100 px cores, particle sizes and densities across
// the benchmark's range: the default must stay within its bound and beat MATPIV's integer
// offset by a wide margin (the issue measured 0.093 px for the old default on such vortices).
TEST(PivDeformation, VortexClassesAtTheNewAccuracy) {
  // Measured 0.0091, 0.0159, 0.0087, 0.0228 px (worst seed); OpenPIV on the benchmark's
  // classes: 0.029–0.078 px.
  const VortexCase cases[] = {{2, 40, 2.5, 0.03, 0.014},
                              {4, 60, 2.0, 0.02, 0.024},
                              {6, 100, 3.0, 0.05, 0.013},
                              {6, 40, 2.5, 0.03, 0.034}};
  int seed = 7;
  double coverage = 0;
  int runs = 0;
  for (const VortexCase& c : cases) {
    const DisplacementField f = samples::make_field(oseen(c.peak, c.core), kSize);
    const WindowTruth truth(f, kSize);
    double worst = 0, worst_matpiv_ratio = 1e9;
    for (int rep = 0; rep < 2; ++rep) {
      ParticleImageParams pp = default_particles(kSize, ++seed);
      pp.diameter_px = c.diameter;
      pp.density_ppp = c.ppp;
      const Pair p = make_pair_images(pp, f);
      const PivEngine def(kSize, deformation_settings());
      const PivEngine matpiv(kSize, PivSettings{});
      const Score sd = score(def, def.process(p.a, p.b), truth);
      const Score sm = score(matpiv, matpiv.process(p.a, p.b), truth);
      std::printf(
          "vortex %.0f px / core %.0f, d %.1f, %.2f ppp, seed %d: RMS %.4f px (replaced %.1f %%), "
          "MATPIV offset %.4f px; 1σ covers %.1f %%\n",
          c.peak, c.core, c.diameter, c.ppp, seed, sd.rms, 100 * sd.replaced, sm.rms,
          100 * sd.coverage);
      worst = std::max(worst, sd.rms);
      coverage += sd.coverage;
      ++runs;
      worst_matpiv_ratio = std::min(worst_matpiv_ratio, sm.rms / sd.rms);
      EXPECT_LE(sd.replaced, 0.02);
    }
    EXPECT_LE(worst, c.bound) << "vortex " << c.peak << "/" << c.core;
    EXPECT_GE(worst_matpiv_ratio, 1.5) << "vortex " << c.peak << "/" << c.core;
  }
  // The stated 1σ (Wieneke's correlation statistics) covers 68 ± 7 % of the actual errors
  // over these classes (measured 74 %: it states the random part, a little generously).
  std::printf("1σ coverage over the vortex classes: %.1f %%\n", 100 * coverage / runs);
  EXPECT_NEAR(coverage / runs, 0.68, 0.07);
}

// Uniform shifts 0–8 px: the default keeps the accuracy the MATPIV default had.
TEST(PivDeformation, UniformShiftsStayAccurate) {
  int seed = 60;
  double coverage = 0;
  for (const cv::Point2d s : {cv::Point2d{0.3, 0.1}, {2.6, 1.4}, {7.2, 5.5}}) {
    const DisplacementField f = [s](cv::Point2d) { return s; };
    const WindowTruth truth(f, kSize);
    const Pair p = make_pair_images(default_particles(kSize, ++seed), f);
    const PivEngine e(kSize, deformation_settings());
    const Score sc = score(e, e.process(p.a, p.b), truth);
    std::printf("shift (%.1f, %.1f): RMS %.4f px; 1σ covers %.1f %%\n", s.x, s.y, sc.rms,
                100 * sc.coverage);
    EXPECT_LE(sc.rms, 0.025);  // measured 0.009–0.015 px; the old default 0.022–0.029
    coverage += sc.coverage / 3;
  }
  std::printf("1σ coverage over the shifts: %.1f %%\n", 100 * coverage);
  EXPECT_NEAR(coverage, 0.68, 0.07);
}

}  // namespace
}  // namespace gd::piv::test
