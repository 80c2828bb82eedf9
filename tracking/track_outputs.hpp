#pragma once
// The files of a `track` output folder: edges.csv (per frame), summary.json (fit, velocities,
// splits, calibration, settings), alpha.png (α(y_h) with band and fit, Fig. 6a),
// trajectories.png (edge paths over the last frame, Fig. 6a inset), alpha_mean.csv (several
// repetitions) and masks.h5 (subsampled masks, written while the repetitions stream).
#include <filesystem>
#include <memory>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/h5_file.hpp"
#include "core/provenance.hpp"
#include "tracking/track_report.hpp"

namespace gd::tracking {

void write_edges_csv(const std::filesystem::path& path, const TrackReport& report,
                     const Provenance& provenance);
void write_alpha_mean_csv(const std::filesystem::path& path, const TrackReport& report,
                          const Provenance& provenance);
nlohmann::json summary_json(const TrackReport& report, const TrackerSettings& settings,
                            const Calibration& calibration);
void plot_alpha(const std::filesystem::path& png, const TrackReport& report);
void plot_trajectories(const std::filesystem::path& png, const TrackReport& report,
                       const Calibration& calibration);

// masks.h5: per repetition a group repetition<i>/ with `masks` (frames × h/s × w/s, uint8 0/1) and
// `frame`.
class MaskWriter {
 public:
  MaskWriter(const std::filesystem::path& path, const Provenance& provenance, int subsample,
             int frame_stride);
  ~MaskWriter();
  void begin_repetition(int run, cv::Size frame_size);
  void add(long frame, const cv::Mat& mask);
  void commit();

 private:
  H5Writer h5_;
  int subsample_, stride_;
  std::unique_ptr<H5Appender> masks_, frames_;
  cv::Size size_;
};

}  // namespace gd::tracking
