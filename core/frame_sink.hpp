#pragma once
// Writes footage: a PNG sequence (a folder), a multi-page TIFF, or a video container
// (frame_sink_factory.hpp picks one; the video plugin implements the last). Like every output
// it is atomic: nothing appears under the final name before commit().
#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

namespace gd {

class OutputSet;

struct FrameSinkOptions {
  double fps = 50.0;
  // Video codec: "ffv1" (lossless), "mjpg", "mp4v" or "h264" (padded to even sizes by repeating
  // the last row/column); empty = lossless FFV1 for .avi/.mkv, mp4v for .mp4/.mov (closer to
  // the footage than x264 at OpenCV's default rate; overlays ask for h264, which browsers play).
  std::string codec;
  int mjpg_quality = 95;
  // The run's outputs, committed together (core/output_set.hpp); null = commit on its own.
  OutputSet* outputs = nullptr;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // CV_8UC1 or CV_8UC3 (BGR, e.g. overlays) everywhere; CV_16UC1 for PNG and TIFF. All
  // frames of one output share the first frame's size and type (video).
  virtual void write(const cv::Mat& frame) = 0;
  virtual void commit() = 0;
  virtual long written() const = 0;
};

}  // namespace gd
