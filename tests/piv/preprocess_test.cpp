// Pre-processing (piv/preprocess.hpp) helps where it should: on synthetic tracers under a known
// uniform shift with something in the way that the correlation would follow instead, the RMS
// error of `piv` against the tracers' shift falls with the filter meant for it. Each scene with
// two seeds. And bad values are one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/h5_file.hpp"
#include "piv/field_reader.hpp"
#include "piv/piv_job.hpp"
#include "piv/preprocess.hpp"
#include "tests/piv/piv_test_helpers.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv {
namespace {

const cv::Size kSize{192, 160};
const cv::Point2d kShift{3.3, -1.7};
constexpr int kFrames = 6;

// Tracers moving by kShift, dimmer than the default so that what is added can dominate.
std::vector<cv::Mat> tracers(std::uint64_t seed, double peak = 90) {
  ParticleImageParams p = test::default_particles(kSize, seed);
  p.peak = peak;
  ParticleImageGenerator g(p);
  std::vector<cv::Mat> out;
  for (int k = 0; k < kFrames; ++k) {
    out.push_back(g.render());
    g.advance([](cv::Point2d) { return kShift; });
  }
  return out;
}

// RMS |error| over the vectors with a value, against kShift, of `piv` with `pre` on the frames.
double rms_error(const std::vector<cv::Mat>& frames, const PreprocessSettings& pre) {
  gd::test::TempDir d;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "f%02zu.png", k);
    cv::imwrite((d / name).string(), frames[k]);
  }
  PivJob job;
  job.inputs = {(d / "f%02d.png").string()};
  job.settings = deformation_settings();
  job.preprocess = pre;
  job.outputs = {(d / "f.h5").string()};
  job.quiet = true;
  (void)run_piv_job(job, Provenance::for_tool("piv", 0, nullptr));
  const FieldSeries s = read_field_h5(d / "f.h5");
  double sum2 = 0;
  std::size_t n = 0;
  for (const auto& f : s.fields)
    for (std::size_t k = 0; k < f.size(); ++k) {
      if (!has_value(f.flag[k])) continue;
      sum2 += std::pow(f.u[k] - kShift.x, 2) + std::pow(f.v[k] - kShift.y, 2);
      ++n;
    }
  return n ? std::sqrt(sum2 / n) : 1e9;
}

void add_to(std::vector<cv::Mat>& frames, const std::function<cv::Mat(int)>& layer) {
  for (int k = 0; k < static_cast<int>(frames.size()); ++k) {
    cv::Mat l = layer(k), out;
    cv::add(frames[k], l, out);  // saturating, like a sensor
    frames[k] = out;
  }
}

// A static bright texture (a lit back wall, scratches, stuck particles) under the tracers: its
// zero-displacement correlation peak competes with theirs. The sequence's minimum removes it.
TEST(Preprocess, BackgroundSubtractionRemovesAStaticPattern) {
  for (const std::uint64_t seed : {3u, 4u}) {
    std::vector<cv::Mat> frames = tracers(seed);
    cv::Mat texture(kSize, CV_64F);
    cv::RNG rng(seed);
    rng.fill(texture, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(texture, texture, cv::Size(), 1.5);
    cv::Mat pattern;
    texture.convertTo(pattern, CV_8U, 400, 60);
    add_to(frames, [&](int) { return pattern; });
    const double raw = rms_error(frames, {});
    PreprocessSettings min;
    min.background = BackgroundMode::Min;
    PreprocessSettings mean;
    mean.background = BackgroundMode::Mean;
    const double with_min = rms_error(frames, min), with_mean = rms_error(frames, mean);
    std::cout << "background: raw " << raw << " min " << with_min << " mean " << with_mean << "\n";
    EXPECT_LT(with_min, 0.5 * raw);
    EXPECT_LT(with_min, 0.1);
    EXPECT_LT(with_mean, 0.5 * raw);
  }
}

// A smooth illumination pattern that drifts its own way from frame to frame (flicker, a moving
// shadow): background subtraction cannot remove what moves; the high-pass does.
TEST(Preprocess, HighpassRemovesSmoothMovingIllumination) {
  for (const std::uint64_t seed : {5u, 6u}) {
    std::vector<cv::Mat> frames = tracers(seed);
    add_to(frames, [&](int k) {
      cv::Mat l(kSize, CV_8U);
      for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x)
          l.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(
              70 * (1 + std::sin(2 * CV_PI * (x + 0.3 * y - 1.0 * k) / 48.0)));
      return l;
    });
    const double raw = rms_error(frames, {});
    PreprocessSettings hp;
    hp.highpass_sigma = 3;
    const double with_hp = rms_error(frames, hp);
    std::cout << "highpass: raw " << raw << " highpass " << with_hp << "\n";
    EXPECT_LT(with_hp, 0.5 * raw);
    EXPECT_LT(with_hp, 0.15);
  }
}

// A few saturated spots (glare, flocs) moving another way than the many dim tracers: their
// energy decides the correlation. Capping at median + 2σ gives every particle a similar
// weight, so the tracers' majority wins.
TEST(Preprocess, CappingTamesBrightOutliers) {
  for (const std::uint64_t seed : {7u, 8u}) {
    std::vector<cv::Mat> frames = tracers(seed, 40);
    ParticleImageParams p = test::default_particles(kSize, seed + 100);
    p.density_ppp = 0.003;
    p.diameter_px = 3;
    p.peak = 255;
    p.background = 0;
    p.noise_sigma = 0;
    ParticleImageGenerator spots(p);
    add_to(frames, [&](int) {
      cv::Mat s = spots.render();
      spots.advance([](cv::Point2d) { return cv::Point2d(-2.0, 2.5); });
      return s;
    });
    const double raw = rms_error(frames, {});
    PreprocessSettings cap;
    cap.cap = true;
    const double with_cap = rms_error(frames, cap);
    std::cout << "outliers: raw " << raw << " cap " << with_cap << "\n";
    EXPECT_LT(with_cap, 0.5 * raw);
  }
}

// A shadow: the right part of the frame lit at 12 %, its tracers moving another way than the
// lit ones. A window reaching over the shadow's edge follows the bright side; CLAHE equalises
// the contrast per tile, so the shadowed particles count by their number again. Scored on the
// shadowed vectors within one window of the edge against the truth at each vector's centre.
TEST(Preprocess, ClaheEqualisesAShadow) {
  for (const std::uint64_t seed : {9u, 10u}) {
    const double edge = 100;
    const cv::Point2d lit = kShift, dark(-1.0, 1.5);
    const DisplacementField flow = [&](cv::Point2d q) { return q.x < edge ? lit : dark; };
    ParticleImageParams p = test::default_particles(kSize, seed);
    ParticleImageGenerator g(p);
    std::vector<cv::Mat> frames;
    for (int k = 0; k < kFrames; ++k) {
      cv::Mat img = g.render(), f;
      img.convertTo(f, CV_64F);
      f(cv::Rect(static_cast<int>(edge), 0, kSize.width - static_cast<int>(edge), kSize.height)) *=
          0.12;
      f.convertTo(img, CV_8U);
      frames.push_back(img);
      g.advance(flow);
    }
    const auto score = [&](const PreprocessSettings& pre) {
      gd::test::TempDir d;
      for (std::size_t k = 0; k < frames.size(); ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "f%zu.png", k);
        cv::imwrite((d / name).string(), frames[k]);
      }
      PivJob job;
      job.inputs = {(d / "f%d.png").string()};
      job.settings = deformation_settings();
      job.preprocess = pre;
      job.outputs = {(d / "f.h5").string()};
      job.quiet = true;
      (void)run_piv_job(job, Provenance::for_tool("piv", 0, nullptr));
      double sum2 = 0;
      std::size_t n = 0;
      for (const auto& f : read_field_h5(d / "f.h5").fields)
        for (int j = 0; j < f.ny(); ++j)
          for (int i = 0; i < f.nx(); ++i) {
            const std::size_t k = f.index(i, j);
            if (f.x[i] < edge || f.x[i] > edge + 32 || !has_value(f.flag[k])) continue;
            sum2 += std::pow(f.u[k] - dark.x, 2) + std::pow(f.v[k] - dark.y, 2);
            ++n;
          }
      return std::sqrt(sum2 / std::max<std::size_t>(1, n));
    };
    PreprocessSettings clahe;
    clahe.clahe_tile = 32;
    const double raw = score({}), with_clahe = score(clahe);
    std::cout << "shadow: raw " << raw << " clahe " << with_clahe << "\n";
    // Measured 1.42 -> 1.28 and 1.43 -> 1.20 px (tiles of 16 and 64 px alike): a modest gain;
    // the edge's windows still mix two motions.
    EXPECT_LT(with_clahe, 0.93 * raw);
  }
}

// The flags reach the run and are recorded in piv_settings.
TEST(Preprocess, FlagsFromTheCommandLine) {
  gd::test::TempDir d;
  const std::vector<cv::Mat> frames = tracers(2);
  for (int k = 0; k < 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "f%d.png", k);
    cv::imwrite((d / name).string(), frames[k]);
  }
  const auto r = gd::test::run_command(
      gd::test::tool("piv").string() + " '" + (d / "f%d.png").string() + "' -o '" +
      (d / "f.h5").string() + "' --quiet --background mean --clahe 32 --highpass 2.5 --cap");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto settings = nlohmann::json::parse(
      H5Reader(d / "f.h5").string_attribute("/", "piv_settings"))["preprocess"];
  EXPECT_EQ(settings["background"], "mean");
  EXPECT_EQ(settings["clahe_tile_px"], 32);
  EXPECT_EQ(settings["highpass_sigma_px"], 2.5);
  EXPECT_EQ(settings["cap"], true);
}

TEST(Preprocess, SameSizeAndDepthOut) {
  for (const int depth : {CV_8U, CV_16U}) {
    ParticleImageParams p = test::default_particles({100, 80}, 9);
    p.depth = depth;
    const cv::Mat img = ParticleImageGenerator(p).render();
    PreprocessSettings s;
    s.clahe_tile = 16;
    s.highpass_sigma = 2;
    s.cap = true;
    const cv::Mat out = Preprocessor(s).apply(img);
    EXPECT_EQ(out.size(), img.size());
    EXPECT_EQ(out.type(), img.type());
    EXPECT_NE(out.data, img.data);
  }
}

TEST(Preprocess, BadValuesAreErrorsNamingTheOption) {
  PreprocessSettings s;
  s.clahe_tile = 4;
  EXPECT_THROW(validate(s), Error);
  s = {};
  s.highpass_sigma = -1;
  EXPECT_THROW(validate(s), Error);
  EXPECT_THROW((void)parse_background("median"), Error);
  s = {};
  s.background = BackgroundMode::Min;
  EXPECT_THROW(Preprocessor(s, cv::Mat()), Error);  // no background image
  PivJob only_csv;
  only_csv.inputs = {"a.png", "b.png"};
  only_csv.average_all = true;
  only_csv.outputs = {"f.csv"};
  EXPECT_THROW(check_job(only_csv), Error);  // nowhere to write the mean
  only_csv.outputs.push_back("f.mat");
  EXPECT_NO_THROW(check_job(only_csv));

  gd::test::TempDir d;
  const std::vector<cv::Mat> frames = tracers(1);
  cv::imwrite((d / "a.png").string(), frames[0]);
  cv::imwrite((d / "b.png").string(), frames[1]);
  const std::string base = gd::test::tool("piv").string() + " '" + (d / "a.png").string() + "' '" +
                           (d / "b.png").string() + "' -o '" + (d / "f.h5").string() + "' --quiet ";
  for (const auto& [flags, key] :
       {std::pair{"--clahe 2", "--clahe"}, std::pair{"--highpass 0", "--highpass"},
        std::pair{"--highpass -3", "--highpass"}, std::pair{"--background median", "--background"},
        std::pair{"--average some", "--average"}, std::pair{"--average 0", "--average"}}) {
    const auto r = gd::test::run_command(base + flags);
    EXPECT_NE(r.exit_code, 0) << flags;
    EXPECT_NE(r.err.find(key), std::string::npos) << flags << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << flags << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(d / "f.h5")) << flags;
  }
}

}  // namespace
}  // namespace gd::piv
