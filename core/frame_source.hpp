#pragma once
// One interface over every kind of footage: video containers (OpenCV + FFmpeg), image
// sequences (a directory, a printf pattern or a glob, naturally sorted, or an explicit list),
// multi-page TIFF stacks and Photron FASTCAM recordings (.cih/.cihx + .mraw). Frames come out grey
// (colour is converted), 8- or 16-bit.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/frame.hpp"

namespace gd {

struct FrameSourceOptions {
  double fps = 0.0;  // > 0 overrides the container's rate for time stamps
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // The next frame in order, nullopt after the last one.
  virtual std::optional<Frame> next() = 0;
  // Frame by index (0-based); Error when out of range or the container cannot seek.
  virtual Frame at(long index) = 0;
  // Number of frames, or -1 when the container does not say.
  virtual long size() const = 0;
  virtual bool random_access() const = 0;

  const std::string& name() const { return name_; }
  cv::Size frame_size() const { return size_; }
  int depth() const { return depth_; }  // CV_8U or CV_16U
  double fps() const { return fps_; }   // 0 when unknown
  // What the camera's own header says (a JSON object's text: record rate, resolution, recorded
  // and held frames, ...), for the provenance of every output; empty for footage without one.
  virtual std::string camera_header() const { return {}; }

 protected:
  FrameSource(std::string name, double fps) : name_(std::move(name)), fps_(fps) {}
  // Converts a decoded image to the grey currency and checks that every frame has the first
  // frame's size and depth; `file` names the file the frame came from in errors.
  Frame make_frame(cv::Mat decoded, long index, const std::string& file);

  std::string name_;
  cv::Size size_{0, 0};
  int depth_ = -1;
  double fps_ = 0.0;
};

// Opens `spec`: a video file, a directory of images, a printf pattern (frames/%05d.png), a
// glob (frames/*.tif), a multi-page TIFF or a single image.
std::unique_ptr<FrameSource> open_frames(const std::string& spec, const FrameSourceOptions& = {});
// Several specs: a list of image files read as one sequence (e.g. `piv A.png B.png`); a
// single spec is the same as open_frames(spec).
std::unique_ptr<FrameSource> open_frames(const std::vector<std::string>& specs,
                                         const FrameSourceOptions& = {});

// Sources, for code that knows what it holds. `numbers` (one per file, increasing) are the
// frames' indices when the names number them (a printf pattern: the number in the name less
// the first one), so a missing file leaves a gap in index and time instead of giving every
// later frame the time of the one before it; empty: the files' positions. at() still takes
// the position in the list.
std::unique_ptr<FrameSource> open_image_list(std::vector<std::string> files, std::string name,
                                             const FrameSourceOptions& = {},
                                             std::vector<long> numbers = {});
std::unique_ptr<FrameSource> open_tiff_stack(const std::string& file,
                                             const FrameSourceOptions& = {});
std::unique_ptr<FrameSource> open_video(const std::string& file, const FrameSourceOptions& = {});
// A Photron FASTCAM recording: its .cih or .cihx header, or its .mraw with the header beside it
// (core/photron_header.hpp); the frame rate comes from the header unless given.
std::unique_ptr<FrameSource> open_photron(const std::string& file, const FrameSourceOptions& = {});

// "img2" < "img10": digit runs compare as numbers.
bool natural_less(const std::string& a, const std::string& b);
bool is_image_file_name(const std::string& path);

}  // namespace gd
