// The light-particle detector: the stage that tells isolated tracers from the dense droplet.
// On real back-lit footage (BeadTracking, black 6 mm and transparent 4 mm beads) it must find the
// transparent beads and nothing else, with parameters set from the bead size and calibration.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/frame_source.hpp"
#include "data_samples/synthetic_droplet.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/light_particles.hpp"

namespace {

using gd::tracking::detect_light_particles;
using gd::tracking::Lighting;
using gd::tracking::LightParticle;
using gd::tracking::LightParticleParams;

constexpr const char* kBeads = "granular/beadtracking_bedload_black_transparent";

struct Score {
  int truth = 0, found = 0, detections = 0, false_detections = 0;
  double recall() const { return static_cast<double>(found) / truth; }
  double false_rate() const { return static_cast<double>(false_detections) / detections; }
};

void score(const std::vector<cv::Point2d>& truth, const std::vector<LightParticle>& det, double tol,
           Score& s) {
  for (const auto& g : truth) {
    ++s.truth;
    for (const auto& d : det)
      if (cv::norm(d.centre - g) <= tol) {
        ++s.found;
        break;
      }
  }
  for (const auto& d : det) {
    ++s.detections;
    bool near = false;
    for (const auto& g : truth) near = near || cv::norm(d.centre - g) <= tol;
    if (!near) ++s.false_detections;
  }
}

// Category-1 (transparent) bead centres per frame; the CSV has MATLAB's 1-based pixels.
std::vector<std::vector<cv::Point2d>> light_bead_truth(const std::filesystem::path& csv,
                                                       int frames) {
  std::vector<std::vector<cv::Point2d>> out(static_cast<std::size_t>(frames));
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::vector<std::string> v;
    std::string t;
    while (std::getline(ss, t, ',')) v.push_back(t);
    if (v.size() < 5 || v[4] != "1") continue;
    const int frame = std::stoi(v[0]);
    if (frame >= 0 && frame < frames)
      out[static_cast<std::size_t>(frame)].push_back(
          {std::stod(v[2]) - 1.0, std::stod(v[3]) - 1.0});
  }
  return out;
}

TEST(LightParticles, FindsTheTransparentBeadsOfRealBackLitFootage) {
  GD_REQUIRE_REAL(dir, kBeads);
  // SOURCE.md / sequence_param.txt: 0.2056 mm/px, transparent beads 4 mm. Nothing else is set:
  // every other parameter is the detector's default, a multiple of the bead diameter.
  const double mm_per_px = 0.2056, bead_mm = 4.0;
  LightParticleParams p;
  p.diameter_px = bead_mm / mm_per_px;
  p.lighting = Lighting::Back;
  // The base mask marks the flume bed (non-zero): excluded.
  const cv::Mat base = cv::imread((dir / "sequence_base_mask.tif").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(base.empty());
  const cv::Mat roi = base == 0;
  auto src = gd::open_frames((dir / "frames").string());
  ASSERT_EQ(src->size(), 20);
  const auto truth = light_bead_truth(dir / "ground_truth" / "tracks_truth.csv", 20);
  Score s;
  double centre_error = 0.0;
  int matched = 0;
  while (auto f = src->next()) {
    const auto levels = gd::tracking::light_levels_otsu(f->image, roi);
    const auto det = detect_light_particles(f->image, p, levels, roi);
    const auto& t = truth[static_cast<std::size_t>(f->index)];
    ASSERT_FALSE(t.empty());
    score(t, det, p.diameter_px / 2.0, s);
    for (const auto& g : t) {
      double best = INFINITY;
      for (const auto& d : det) best = std::min(best, cv::norm(d.centre - g));
      if (best <= p.diameter_px / 2.0) {
        centre_error += best;
        ++matched;
      }
    }
  }
  std::cout << "light beads: found " << s.found << "/" << s.truth << " (" << 100.0 * s.recall()
            << " %), detections " << s.detections << ", farther than half a diameter from every "
            << "light bead: " << s.false_detections << " (" << 100.0 * s.false_rate()
            << " %), mean centre error " << centre_error / matched << " px\n";
  EXPECT_EQ(s.truth, 1554);  // 77-78 light beads in each of the 20 frames
  EXPECT_GE(s.recall(), 0.90);
  EXPECT_LE(s.false_rate(), 0.10);
  EXPECT_LT(centre_error / matched, 0.15 * p.diameter_px);
}

TEST(LightParticles, OpenLightAreasAndGapsAreNoParticles) {
  // A light field with dark discs (opaque beads against back light) and no light particle.
  cv::Mat img(200, 300, CV_8U, cv::Scalar(215));
  const double d_dark = 29.0;
  for (int y = 40; y < 200; y += 28)
    for (int x = 20; x < 300; x += 30)
      cv::circle(img, {x + (y / 28 % 2) * 15, y}, 14, cv::Scalar(5), cv::FILLED);
  cv::Mat noise(img.size(), CV_8U);
  cv::randn(noise, 0, 3);
  img += noise;
  LightParticleParams p;
  p.diameter_px = 19.5;
  p.lighting = Lighting::Back;
  const auto levels = gd::tracking::light_levels_otsu(img);
  EXPECT_TRUE(detect_light_particles(img, p, levels).empty())
      << "dark discs of " << d_dark << " px";
  // A uniform light field has no particle either, in any lighting.
  const cv::Mat flat(100, 100, CV_8U, cv::Scalar(200));
  p.lighting = Lighting::Front;
  EXPECT_TRUE(detect_light_particles(flat, p, {10.0, 100.0}).empty());
}

TEST(LightParticles, FindsIsolatedTracersInTheBlackBulk) {
  // Front light, the paper's set-up: 1.7 mm tracers at 0.39 mm/px (4.4 px) among black beads.
  gd::samples::DropletClipParams cp;
  cp.mode = gd::samples::DropletClipParams::Mode::Straight;
  cp.origin_px = {420.0, 60.0};  // the small droplet in a corner
  const gd::samples::SyntheticDropletClip clip(cp);
  LightParticleParams p;
  p.diameter_px = cp.bulk_mm / cp.mm_per_px;
  Score isolated_score;
  int isolated_flagged = 0, isolated_truth_found = 0, any_found = 0;
  for (int frame : {0, 7, 13}) {
    const cv::Mat img = clip.render(frame);
    const auto all = clip.tracers(frame);
    // Tracers with no other tracer touching them, away from the droplet and the image border.
    std::vector<cv::Point2d> isolated;
    const cv::Mat drop = clip.truth_mask(frame);
    cv::Mat near_drop;
    cv::dilate(drop, near_drop, cv::Mat::ones(15, 15, CV_8U));
    for (const auto& t : all) {
      bool alone = t.x > 8 && t.y > 8 && t.x < img.cols - 9 && t.y < img.rows - 9 &&
                   !near_drop.at<uchar>(static_cast<int>(t.y), static_cast<int>(t.x));
      for (const auto& o : all)
        if (&o != &t && cv::norm(o - t) < 1.5 * p.diameter_px) alone = false;
      if (alone) isolated.push_back(t);
    }
    const auto levels = gd::tracking::light_levels_otsu(img);
    const auto det = detect_light_particles(img, p, levels);
    std::vector<LightParticle> iso_det;
    for (const auto& d : det)
      if (d.isolated) iso_det.push_back(d);
    for (const auto& t : isolated)
      for (const auto& d : det)
        if (cv::norm(d.centre - t) <= p.diameter_px / 2.0) {
          ++any_found;
          break;
        }
    for (const auto& t : isolated)
      for (const auto& d : iso_det)
        if (cv::norm(d.centre - t) <= p.diameter_px / 2.0) {
          ++isolated_truth_found;
          break;
        }
    // Every detection must be a tracer (any tracer, isolated or not).
    Score s;
    score(all, det, p.diameter_px / 2.0, s);
    isolated_score.truth += static_cast<int>(isolated.size());
    isolated_score.detections += s.detections;
    isolated_score.false_detections += s.false_detections;
    isolated_flagged += static_cast<int>(iso_det.size());
  }
  const double recall = static_cast<double>(isolated_truth_found) / isolated_score.truth;
  std::cout << "isolated tracers found " << isolated_truth_found << "/" << isolated_score.truth
            << " (detected at all: " << any_found << "), detections " << isolated_score.detections
            << " of which not a tracer " << isolated_score.false_detections << "\n";
  EXPECT_GT(isolated_score.truth, 300);
  EXPECT_GE(recall, 0.95);
  EXPECT_LE(isolated_score.false_rate(), 0.02);
  EXPECT_GT(isolated_flagged, 0);
}

}  // namespace
