// Accuracy on synthetic particle images with a known displacement (Gaussian particles rendered
// at their exact displaced positions by core's generator, never by warping an image).
#include <cstdio>
#include <cstring>

#include "data_samples/displacement_fields.hpp"
#include "piv/multipass.hpp"
#include "tests/piv/piv_test_helpers.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv::test {
namespace {

const cv::Size kSize(512, 512);

struct ComponentStats {
  double rms_u, rms_v, bias_u, bias_v, valid;
};

ComponentStats uniform_case(cv::Point2d shift, const ParticleImageParams& pp,
                            const PivSettings& s = {}) {
  PivEngine e(pp.size, s);
  const DisplacementField f = [shift](cv::Point2d) { return shift; };
  const Pair p = make_pair_images(pp, f);
  const VectorField vf = e.process(p.a, p.b);
  double su = 0, sv = 0, su2 = 0, sv2 = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < vf.size(); ++k) {
    if (vf.flag[k] != VectorFlag::Valid) continue;
    const double eu = vf.u[k] - shift.x, ev = vf.v[k] - shift.y;
    su += eu, sv += ev, su2 += eu * eu, sv2 += ev * ev;
    ++n;
  }
  return {std::sqrt(su2 / n), std::sqrt(sv2 / n), su / n, sv / n,
          static_cast<double>(n) / vf.size()};
}

// The targets with the default schedule (MATPIV multin 64,64,32,32, 50 % overlap):
// per component RMS error <= 0.03 px, |bias| <= 0.01 px, >= 95 % valid, shifts 0–8 px.
TEST(PivSynthetic, UniformShiftsMeetAccuracyTargets) {
  const std::vector<cv::Point2d> shifts{{0, 0},     {0.25, 0.5}, {1.5, 0.75}, {2.3, 3.6},
                                        {4.5, 4.2}, {5.8, 6.5},  {7.5, 0.3},  {8.0, 8.0}};
  int seed = 1;
  for (const cv::Point2d s : shifts) {
    const ComponentStats st = uniform_case(s, default_particles(kSize, ++seed));
    std::printf("shift (%.2f, %.2f): RMS (%.4f, %.4f) px, bias (%+.4f, %+.4f) px, valid %.1f %%\n",
                s.x, s.y, st.rms_u, st.rms_v, st.bias_u, st.bias_v, 100 * st.valid);
    EXPECT_LE(st.rms_u, 0.03) << "shift " << s.x << "," << s.y;
    EXPECT_LE(st.rms_v, 0.03) << "shift " << s.x << "," << s.y;
    EXPECT_LE(std::abs(st.bias_u), 0.01) << "shift " << s.x << "," << s.y;
    EXPECT_LE(std::abs(st.bias_v), 0.01) << "shift " << s.x << "," << s.y;
    EXPECT_GE(st.valid, 0.95) << "shift " << s.x << "," << s.y;
  }
}

// The corners of the particle range (2–3 px, 0.02–0.05 ppp), 8- and 16-bit, at the
// hardest shift (half a pixel in both components, where the integer offset leaves the largest
// residual). Measured there: RMS up to 0.038 px (3 px particles at 0.02 ppp, ~20 per window),
// above the 0.03 px met at the centre of the range; this guards that figure with a 0.04 px
// bound (README, PIV: accuracy) while bias and valid fraction keep the targets.
TEST(PivSynthetic, UniformShiftAcrossParticleRangeSlow) {
  for (double d : {2.0, 3.0})
    for (double ppp : {0.02, 0.05})
      for (int depth : {CV_8U, CV_16U}) {
        ParticleImageParams pp =
            default_particles(kSize, 40 + static_cast<int>(10 * d + 100 * ppp));
        pp.diameter_px = d;
        pp.density_ppp = ppp;
        pp.depth = depth;
        const ComponentStats st = uniform_case({3.5, 2.5}, pp);
        std::printf(
            "d %.1f px, %.2f ppp, %d-bit: RMS (%.4f, %.4f), bias (%+.4f, %+.4f), valid %.1f %%\n",
            d, ppp, depth == CV_8U ? 8 : 16, st.rms_u, st.rms_v, st.bias_u, st.bias_v,
            100 * st.valid);
        EXPECT_LE(std::max(st.rms_u, st.rms_v), 0.04);
        EXPECT_LE(std::max(std::abs(st.bias_u), std::abs(st.bias_v)), 0.01);
        EXPECT_GE(st.valid, 0.95);
      }
}

// MATPIV's raw zero-padded correlation pulls subpixel estimates towards the integer offset;
// the overlap-weight correction (default) removes that bias. This keeps the reason honest.
TEST(PivSynthetic, WeightCorrectionRemovesTheLinearCorrelationBias) {
  PivSettings matpiv;
  matpiv.overlap_weight_correction = false;
  const ComponentStats raw = uniform_case({2.5, 1.5}, default_particles(kSize, 9), matpiv);
  const ComponentStats fixed = uniform_case({2.5, 1.5}, default_particles(kSize, 9));
  std::printf("shift (2.5, 1.5): bias raw (%+.4f, %+.4f), corrected (%+.4f, %+.4f)\n", raw.bias_u,
              raw.bias_v, fixed.bias_u, fixed.bias_v);
  EXPECT_LT(raw.bias_u, -0.01);  // towards zero residual, i.e. below the true +0.5
  EXPECT_LT(std::abs(fixed.bias_u), 0.01);
  EXPECT_LT(std::abs(fixed.bias_v), 0.01);
}

struct FlowCase {
  const char* name;
  samples::FieldSpec spec;
};

double flow_rms(const FlowCase& c, bool deform, ImageInterpolation interp, double* valid) {
  PivSettings s;
  s.deform = deform;
  s.deform_interpolation = interp;
  PivEngine e(kSize, s);
  const DisplacementField f = samples::make_field(c.spec, kSize);
  const Pair p = make_pair_images(default_particles(kSize, 21), f);
  const ErrorStats st = field_errors(e.process(p.a, p.b), f);
  *valid = st.valid_fraction;
  return st.rms;
}

// Linear shear and a Lamb–Oseen vortex: RMS error (of the error vector, valid vectors) <= 0.1 px
// with --deform, and better than MATPIV's integer offset.
TEST(PivSynthetic, DeformationBeatsIntegerOffsetInShearAndVortex) {
  samples::FieldSpec shear;
  shear.kind = "shear";
  shear.shear = 0.03;
  shear.shift = {1.0, 0.5};
  samples::FieldSpec vortex;
  vortex.kind = "vortex";
  vortex.circulation = 2500;
  vortex.core_px = 60;
  vortex.shift = {0, 0};
  for (const FlowCase& c :
       {FlowCase{"shear du/dy 0.03", shear}, FlowCase{"Oseen vortex", vortex}}) {
    double v_plain = 0, v_def = 0, v_bil = 0;
    const double plain = flow_rms(c, false, ImageInterpolation::BSpline, &v_plain);
    const double def = flow_rms(c, true, ImageInterpolation::BSpline, &v_def);
    const double bil = flow_rms(c, true, ImageInterpolation::Bilinear, &v_bil);
    std::printf(
        "%s: RMS error %.4f px integer offset (valid %.1f %%), %.4f deform B-spline "
        "(%.1f %%), %.4f deform bilinear (%.1f %%)\n",
        c.name, plain, 100 * v_plain, def, 100 * v_def, bil, 100 * v_bil);
    EXPECT_LE(def, 0.1) << c.name;
    EXPECT_LT(def, plain) << c.name;
    EXPECT_GE(v_def, 0.9) << c.name;
  }
}

// Results must not depend on the thread count: bit-identical fields.
TEST(PivSynthetic, ThreadCountDoesNotChangeResults) {
  samples::FieldSpec vortex;
  vortex.kind = "vortex";
  vortex.circulation = 2500;
  vortex.core_px = 60;
  const DisplacementField f = samples::make_field(vortex, {256, 256});
  const Pair p = make_pair_images(default_particles({256, 256}, 3), f);
  for (bool deform : {false, true}) {
    std::vector<VectorField> out;
    for (int threads : {1, 2, 3}) {
      PivSettings s;
      s.deform = deform;
      s.threads = threads;
      out.push_back(PivEngine({256, 256}, s).process(p.a, p.b));
    }
    for (std::size_t t = 1; t < out.size(); ++t)
      for (std::size_t k = 0; k < out[0].size(); ++k) {
        ASSERT_EQ(std::memcmp(&out[0].u[k], &out[t].u[k], sizeof(double)), 0);
        ASSERT_EQ(std::memcmp(&out[0].v[k], &out[t].v[k], sizeof(double)), 0);
        ASSERT_EQ(out[0].flag[k], out[t].flag[k]);
      }
  }
}

}  // namespace
}  // namespace gd::piv::test
