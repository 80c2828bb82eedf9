// Round trip of a `track` output folder: run_track_job writes it, read_track_output and
// read_masks read back what the report held; incomplete folders are errors; the library's
// errors name settings, not flags.
#include <cmath>
#include <fstream>

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "data_samples/synthetic_droplet.hpp"
#include "tests/support/test_support.hpp"
#include "tracking/track_job.hpp"
#include "tracking/track_names.hpp"
#include "tracking/track_reader.hpp"

namespace {

namespace fs = std::filesystem;
using gd::samples::DropletClipParams;
using gd::samples::SyntheticDropletClip;
using namespace gd::tracking;

gd::Provenance prov() {
  gd::Provenance p;
  p.tool = "track";
  p.version = "test";
  p.command_line = "track test";
  return p;
}

TrackJob job_for(const std::vector<std::string>& inputs, const fs::path& out) {
  TrackJob job;
  job.inputs = inputs;
  job.output = out.string();
  job.calibration.mm_per_px = 0.39;
  job.track.quiet = true;
  return job;
}

void expect_same_number(double a, double b, const std::string& what) {
  if (std::isnan(a))
    EXPECT_TRUE(std::isnan(b)) << what;
  else
    EXPECT_DOUBLE_EQ(a, b) << what;
}

TEST(TrackReader, RoundTripOfOneAndOfSeveralRuns) {
  for (int n_repetitions : {1, 2}) {
    gd::test::TempDir tmp;
    std::vector<std::string> inputs;
    for (int i = 0; i < n_repetitions; ++i) {
      DropletClipParams p;
      p.frames = 100;
      p.seed = 40 + static_cast<std::uint64_t>(i);
      p.alpha_asym_deg = 55.0 + 5.0 * i;
      inputs.push_back((tmp / ("clip" + std::to_string(i) + ".avi")).string());
      gd::samples::write_clip(SyntheticDropletClip(p), inputs.back());
    }
    const TrackJobResult res = run_track_job(job_for(inputs, tmp / "out"), prov());
    const TrackOutput t = read_track_output(tmp / "out");
    EXPECT_DOUBLE_EQ(t.calibration.mm_per_px, 0.39);
    EXPECT_DOUBLE_EQ(t.calibration.fps, 50.0);  // from the video
    EXPECT_EQ(t.command_line, "track test");
    ASSERT_EQ(t.repetitions.size(), res.report.repetitions.size());
    expect_same_number(t.fit.alpha_asym_deg, res.report.fit.alpha_asym_deg, "alpha_asym");
    expect_same_number(t.fit.alpha_asym_se, res.report.fit.alpha_asym_se, "alpha_asym_se");
    expect_same_number(t.fit.k2_per_mm, res.report.fit.k2_per_mm, "k2");
    EXPECT_EQ(t.fit.converged, res.report.fit.converged);
    expect_same_number(t.velocities.v_vert_mm_s, res.report.velocities.v_vert_mm_s, "v_vert");
    expect_same_number(t.velocities.v_hor_mm_s, res.report.velocities.v_hor_mm_s, "v_hor");
    for (std::size_t r = 0; r < t.repetitions.size(); ++r) {
      const auto& a = res.report.repetitions[r];
      const auto& b = t.repetitions[r];
      EXPECT_EQ(b.input, inputs[r]);
      EXPECT_EQ(b.origin_px, a.origin_px);
      EXPECT_EQ(b.frame_size, a.frame_size);
      ASSERT_EQ(b.records.size(), a.records.size());
      for (std::size_t k = 0; k < a.records.size(); ++k) {
        const auto& x = a.records[k];
        const auto& y = b.records[k];
        EXPECT_EQ(x.frame, y.frame);
        expect_same_number(x.left.px.x, y.left.px.x, "left x");
        expect_same_number(x.right.px.y, y.right.px.y, "right y");
        expect_same_number(x.alpha_deg, y.alpha_deg, "alpha");
        EXPECT_NEAR(x.y_h_px, y.y_h_px, 1e-9);
        EXPECT_EQ(x.n_fragments, y.n_fragments);
        EXPECT_EQ(x.flag, y.flag);
        EXPECT_EQ(std::isfinite(x.band_px), std::isfinite(y.band_px)) << "band, frame " << k;
        if (std::isfinite(x.band_px)) {
          EXPECT_NEAR(x.band_px, y.band_px, 1e-9);
        }
        EXPECT_EQ(x.band_fragment, y.band_fragment);
        if (std::isfinite(x.band_px)) {
          EXPECT_NEAR(b.band_diameters[k] * a.droplet_px, x.band_px, 1e-9);
        }
      }
      ASSERT_EQ(b.splits.size(), a.splits.size());
      for (std::size_t k = 0; k < a.splits.size(); ++k) {
        EXPECT_EQ(b.splits[k].frame, a.splits[k].frame);
        EXPECT_DOUBLE_EQ(b.splits[k].time_s, a.splits[k].time_s);
        EXPECT_EQ(b.splits[k].children, a.splits[k].children);
        EXPECT_EQ(b.splits[k].generation, a.splits[k].generation);
        EXPECT_EQ(b.splits[k].band_below_frame, a.splits[k].band_below_frame);
        expect_same_number(b.splits[k].band_below_time_s, a.splits[k].band_below_time_s,
                           "band below");
      }
      // The band's timeline: the clip's band narrows from its lobes' size to nothing.
      expect_same_number(b.band_below_time_s, a.band_below_time_s, "band below (repetition)");
      ASSERT_FALSE(a.splits.empty());
      EXPECT_DOUBLE_EQ(b.detachment_time_s, a.splits.front().time_s);
      EXPECT_TRUE(std::isfinite(b.band_min_mm));
      expect_same_number(b.fit.alpha_asym_deg, a.fit.alpha_asym_deg, "run alpha_asym");
      const MaskFrames m = read_masks(tmp / "out" / names::kMasksH5, static_cast<int>(r));
      EXPECT_EQ(m.subsample, 2);
      EXPECT_EQ(m.stride, 5);
      ASSERT_EQ(m.masks.size(), 20u);  // every 5th of 100 frames
      EXPECT_EQ(m.frame[3], 15);
      EXPECT_EQ(m.masks[0].cols, a.frame_size.width / 2);
      EXPECT_GT(cv::countNonZero(m.masks[0]), 100);
    }
  }
}

TEST(TrackReader, IncompleteFoldersAndMissingSettingsAreErrors) {
  gd::test::TempDir tmp;
  DropletClipParams p;
  p.frames = 60;
  const std::string clip = (tmp / "clip.avi").string();
  gd::samples::write_clip(SyntheticDropletClip(p), clip);
  {
    TrackJob job = job_for({clip}, tmp / "noscale");
    job.calibration.mm_per_px = 0.0;
    try {
      run_track_job(job, prov());
      FAIL() << "no scale accepted";
    } catch (const gd::Error& e) {
      EXPECT_EQ(e.where(), kSettingScale);
      EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(tmp / "noscale"));
  }
  run_track_job(job_for({clip}, tmp / "out"), prov());
  for (const char* f : {names::kEdgesCsv, names::kSummaryJson, names::kMasksH5}) {
    const fs::path copy = tmp / (std::string("without_") + f);
    fs::copy(tmp / "out", copy);
    fs::remove(copy / f);
    try {
      (void)read_track_output(copy);
      FAIL() << "read without " << f;
    } catch (const gd::Error& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
  {  // edges.csv cut in a row
    const fs::path copy = tmp / "cut";
    fs::copy(tmp / "out", copy);
    std::ifstream in(copy / names::kEdgesCsv);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    std::ofstream(copy / names::kEdgesCsv) << text.substr(0, text.rfind(',') - 1);
    EXPECT_THROW((void)read_track_output(copy), gd::Error);
  }
  EXPECT_THROW((void)read_track_output(tmp / "absent"), gd::Error);
}

}  // namespace
