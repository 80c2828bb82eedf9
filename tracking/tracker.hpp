#pragma once
// One run of the tracker over footage, streamed frame by frame: segmentation, bodies and bands
// at particle resolution (droplet_bodies), fragments and splits, bottom profile and leading
// edges, α and y_h. Only the per-frame records (and the
// previous frame's labels) are kept, so memory does not grow with the video's length beyond
// them; masks and overlay frames go to their sinks as they are made.
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/calibration.hpp"
#include "core/frame_sink.hpp"
#include "core/frame_source.hpp"
#include "tracking/repetition_average.hpp"
#include "tracking/settings.hpp"
#include "tracking/track_types.hpp"

namespace gd::tracking {

struct TrackSinks {
  // Every `mask_stride`-th frame's droplet mask (CV_8U, 255 = droplet, full size).
  std::function<void(long frame, const cv::Mat& mask)> mask;
  FrameSink* overlay = nullptr;  // frames with the outline, edges and origin drawn in
};

struct RepetitionResult {
  std::string input;
  std::string footage;  // its fingerprint (core/footage_fingerprint.hpp), set by the track job
  long frames_read = 0;
  cv::Size frame_size;
  std::vector<FrameRecord> records;
  EdgePoint left0, right0;   // edges in the first frame
  cv::Point2d origin_px;     // of α
  cv::Point2d centroid0_px;  // of the initial droplet
  double initial_area_px = 0.0;
  std::vector<SplitEvent> splits;
  std::vector<FragmentInfo> fragments;
  // First frame the initial droplet's band was thinner than the band criterion (-1: never).
  double droplet_px = kNaN;  // droplet-particle diameter, the band's unit
  long band_below_frame = -1;
  double band_below_time_s = kNaN;
  double white_threshold = 0.0, fraction_threshold = 0.0, dark_level = 0.0;
  std::string stop_reason;  // empty: ran to the end of the footage
  cv::Mat last_frame;       // 8-bit, for the trajectory plot

  // Filled by analyse_repetition().
  long fit_last_frame = -1;  // last frame of the first split's α(y_h)
  bool no_split = false;
  AlphaSeries alpha;  // the (y_h, α) points offered to the fit
  FitResult fit;
  Velocities velocities;
};

struct TrackOptions {
  long first_frame = 0;  // frames before it are skipped
  long last_frame = -1;  // < 0: to the end
  bool quiet = false;    // no progress on stderr
};

class Tracker {
 public:
  Tracker(TrackerSettings settings, Calibration calibration, cv::Mat roi = {},
          cv::Mat background = {});
  // Errors (gd::Error naming the input and frame): no droplet in the first frame, a first
  // droplet that touches the image or ROI border, a clip shorter than the fit needs.
  RepetitionResult track(FrameSource& source, const TrackSinks& sinks = {},
                         const TrackOptions& = {}) const;

 private:
  TrackerSettings s_;
  Calibration cal_;
  cv::Mat roi_, background_;
};

// The fit of α(y_h) and the leading-edge velocities of one repetition.
void analyse_repetition(RepetitionResult& run, const TrackerSettings& settings,
                        const Calibration& calibration);

}  // namespace gd::tracking
