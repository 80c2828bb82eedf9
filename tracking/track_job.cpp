#include "tracking/track_job.hpp"

#include "core/output_set.hpp"

#include <sys/resource.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "core/atomic_path.hpp"
#include "core/error.hpp"
#include "core/footage_fingerprint.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/frame_source.hpp"
#include "core/image_file.hpp"
#include "core/json_writer.hpp"
#include "tracking/track_names.hpp"
#include "tracking/track_outputs.hpp"

namespace gd::tracking {

namespace fs = std::filesystem;

namespace {

cv::Mat read_mask(const std::string& file, bool excludes) {
  const cv::Mat m = read_grey_image(file, "mask");
  cv::Mat roi = excludes ? (m == 0) : (m != 0);
  if (cv::countNonZero(roi) == 0) throw Error(file, "the mask leaves no pixel to analyse");
  return roi;
}

cv::Mat read_background(const std::string& file) {
  auto src = open_frames(file);
  auto f = src->next();
  if (!f) throw Error(file, "the background holds no frame");
  return f->image;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kB
}

}  // namespace

TrackJobResult run_track_job(const TrackJob& job, Provenance prov) {
  const TrackerSettings& s = job.settings;
  s.validate();
  Calibration cal = job.calibration;
  if (!cal.has_scale()) throw Error(kSettingScale, "required: particle sizes are in mm");
  if (job.inputs.empty()) throw Error("inputs", "no footage given");
  if (job.output.empty()) throw Error("output", "no output folder given");
  std::vector<std::unique_ptr<FrameSource>> sources;
  // The output folder is checked before any work: it may not be an input's folder, the current
  // folder or one holding files track did not write (docs/architecture.md, Safety of your data).
  OutputSet outputs(prov.tool.empty() ? "track" : prov.tool);
  std::error_code ec;
  for (const auto& in : job.inputs)
    if (std::filesystem::exists(in, ec)) outputs.add_input(in);
  if (!job.roi_mask.empty()) outputs.add_input(job.roi_mask);
  if (!job.background.empty()) outputs.add_input(job.background);
  outputs.declare(job.output, AtomicPath::Kind::Directory);
  for (const auto& in : job.inputs) sources.push_back(open_frames(in, {cal.fps}));
  if (!cal.has_fps()) {
    if (sources.front()->fps() > 0)
      cal.fps = sources.front()->fps();
    else
      throw Error(kSettingFps, "required: " + job.inputs.front() + " carries no frame rate");
  }
  prov.calibration = cal;
  const cv::Mat roi =
      job.roi_mask.empty() ? cv::Mat() : read_mask(job.roi_mask, job.roi_mask_excludes);
  const cv::Mat background = job.background.empty() ? cv::Mat() : read_background(job.background);
  const Tracker tracker(s, cal, roi, background);

  AtomicPath out(job.output, AtomicPath::Kind::Directory, false, &outputs);
  const fs::path dir = out.partial();
  MaskWriter masks(dir / names::kMasksH5, prov, s.mask_subsample, s.mask_stride);
  std::vector<RepetitionResult> repetitions;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    masks.begin_repetition(static_cast<int>(i), sources[i]->frame_size());
    std::unique_ptr<FrameSink> sink;
    if (job.overlay) {
      FrameSinkOptions so;
      so.fps = cal.fps;
      // Lossless: OpenCV's MJPEG writer left decode errors in the last block of odd-sized frames.
      so.codec = "ffv1";
      sink = create_frame_sink(
          dir / (sources.size() > 1 ? "overlay_repetition" + std::to_string(i) + ".avi"
                                    : "overlay.avi"),
          so);
    }
    TrackSinks sinks;
    sinks.mask = [&](long frame, const cv::Mat& m) { masks.add(frame, m); };
    sinks.overlay = sink.get();
    repetitions.push_back(tracker.track(*sources[i], sinks, job.track));
    repetitions.back().footage = fingerprint_footage({job.inputs[i]}, {cal.fps}).to_json();
    if (sink) sink->commit();
    if (!repetitions.back().stop_reason.empty())  // a warning, not progress: quiet keeps it
      std::cerr << job.log_name << ": warning: " << job.inputs[i] << ": "
                << repetitions.back().stop_reason << "\n";
    sources[i].reset();  // close the footage before the next run
  }
  TrackJobResult result;
  result.calibration = cal;
  result.report = make_report(std::move(repetitions), s, cal);
  const TrackReport& report = result.report;
  nlohmann::json summary = summary_json(report, s, cal);
  summary[names::summary::kInputs] = job.inputs;
  summary["resources"] = {{"peak_rss_mb", peak_rss_mb()}};
  write_edges_csv(dir / names::kEdgesCsv, report, prov);
  if (report.repetitions.size() > 1) write_alpha_mean_csv(dir / names::kAlphaMeanCsv, report, prov);
  plot_alpha(dir / names::kAlphaPng, report);
  plot_trajectories(dir / names::kTrajectoriesPng, report, cal);
  masks.commit();
  write_json(dir / names::kSummaryJson, summary, prov);
  out.commit();
  outputs.commit();
  result.summary = std::move(summary);
  return result;
}

}  // namespace gd::tracking
