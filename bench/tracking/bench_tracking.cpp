// Tracker timings (no peer: the paper's MATLAB tracker is not published). Frames are rendered
// before the clock starts, so only the tracker is measured.
#include <filesystem>
#include <memory>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include "core/frame_source.hpp"
#include "data_samples/synthetic_droplet.hpp"
#include "tracking/exp_fit.hpp"
#include "tracking/light_particles.hpp"
#include "tracking/segmentation.hpp"
#include "tracking/tracker.hpp"

namespace {

using namespace gd::tracking;

gd::samples::DropletClipParams params(double scale) {
  gd::samples::DropletClipParams p;
  p.size = {static_cast<int>(512 * scale), static_cast<int>(384 * scale)};
  p.mm_per_px = 0.39 / scale;
  p.origin_px = {256.0 * scale, 100.0 * scale};
  p.frames = 60;
  return p;
}

// Pre-rendered frames as a FrameSource.
class Frames : public gd::FrameSource {
 public:
  explicit Frames(std::vector<cv::Mat> f) : FrameSource("bench", 50.0), f_(std::move(f)) {
    size_ = f_.front().size();
    depth_ = CV_8U;
  }
  std::optional<gd::Frame> next() override {
    if (i_ >= static_cast<long>(f_.size())) return std::nullopt;
    return at(i_++);
  }
  gd::Frame at(long i) override { return {f_[static_cast<std::size_t>(i)], i, i / 50.0}; }
  long size() const override { return static_cast<long>(f_.size()); }
  bool random_access() const override { return true; }
  void rewind() { i_ = 0; }

 private:
  std::vector<cv::Mat> f_;
  long i_ = 0;
};

void BM_TrackClip(benchmark::State& st) {
  const double scale = static_cast<double>(st.range(0)) / 100.0;
  const auto p = params(scale);
  const gd::samples::SyntheticDropletClip clip(p);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < p.frames; ++i) frames.push_back(clip.render(i));
  Frames src(frames);
  gd::Calibration cal;
  cal.mm_per_px = p.mm_per_px;
  cal.fps = p.fps;
  TrackerSettings s;
  s.fit.min_points = 4;
  const Tracker tr(s, cal);
  TrackOptions o;
  o.quiet = true;
  for (auto _ : st) {
    src.rewind();
    benchmark::DoNotOptimize(tr.track(src, {}, o));
  }
  st.counters["frames/s"] = benchmark::Counter(static_cast<double>(p.frames) * st.iterations(),
                                               benchmark::Counter::kIsRate);
  st.counters["px"] = p.size.area();
}
BENCHMARK(BM_TrackClip)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_SegmentFrame(benchmark::State& st) {
  const auto p = params(1.0);
  const gd::samples::SyntheticDropletClip clip(p);
  const cv::Mat f = clip.render(30);
  TrackerSettings s;
  s.segmentation.remove_tracers = st.range(0) != 0;
  DropletSegmenter seg(s, p.mm_per_px);
  for (auto _ : st) benchmark::DoNotOptimize(seg.segment(f));
}
BENCHMARK(BM_SegmentFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_LightParticlesRealFrame(benchmark::State& st) {
  const std::filesystem::path f = std::filesystem::path(GD_SOURCE_DIR) /
                                  "../shared/real/granular/beadtracking_bedload_black_transparent/"
                                  "frames/BaumerBim10MegaAmont0507Image72040.tif";
  const cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
  if (img.empty()) {
    st.SkipWithError("real frame absent");
    return;
  }
  LightParticleParams p;
  p.diameter_px = 4.0 / 0.2056;
  p.lighting = Lighting::Back;
  const LightLevels lv = light_levels_otsu(img);
  LightParticleWorkspace ws;
  std::size_t n = 0;
  for (auto _ : st) n = detect_light_particles(img, p, lv, {}, ws).size();
  st.counters["particles"] = static_cast<double>(n);
}
BENCHMARK(BM_LightParticlesRealFrame)->Unit(benchmark::kMillisecond);

void BM_Fit(benchmark::State& st) {
  std::vector<double> y, a;
  for (int i = 0; i < st.range(0); ++i) {
    y.push_back(0.5 * i);
    a.push_back(120.0 * std::exp(-0.05 * y.back()) + 60.0 + 0.5 * std::sin(i));
  }
  for (auto _ : st) benchmark::DoNotOptimize(fit_splitting_angle(y, a, FitSettings{}));
}
BENCHMARK(BM_Fit)->Arg(200)->Arg(2000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
