// Video containers through OpenCV's FFmpeg backend. OpenCV decodes to 8-bit BGR, so video
// frames come out 8-bit grey; 16-bit footage is read from TIFF stacks or PNG sequences.
#include <cmath>

#include <opencv2/videoio.hpp>

#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/video_plugin_api.hpp"

namespace gd {

namespace {

class VideoSource final : public FrameSource {
 public:
  VideoSource(std::string file, const FrameSourceOptions& opt)
      : FrameSource(file, opt.fps), file_(std::move(file)) {
    open();
    if (fps_ <= 0) {
      const double container_fps = cap_.get(cv::CAP_PROP_FPS);
      if (std::isfinite(container_fps) && container_fps > 0) fps_ = container_fps;
    }
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    count_ = (std::isfinite(n) && n > 0) ? static_cast<long>(std::lround(n)) : -1;
    auto first = read_next();
    if (!first)
      throw Error::at_frame(file_, 0, "cannot decode: no frames (empty, corrupt or not a video)");
    first_ = std::move(first);
  }

  std::optional<Frame> next() override {
    if (first_) return std::exchange(first_, std::nullopt);
    return read_next();
  }

  Frame at(long index) override {
    if (index < 0 || (count_ >= 0 && index >= count_))
      throw Error::at_frame(file_, index,
                            "out of range (video has " + std::to_string(count_) + " frames)");
    first_.reset();
    if (index != pos_) {
      // Seeking is exact for intra-only codecs (FFV1, MJPG); for inter codecs FFmpeg lands on
      // the nearest key frame and decodes forward, which OpenCV handles.
      if (!cap_.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index)))
        throw Error::at_frame(file_, index, "the container does not allow seeking");
      pos_ = index;
    }
    auto f = read_next();
    if (!f) throw Error::at_frame(file_, index, "cannot decode: truncated or corrupt");
    return *std::move(f);
  }

  long size() const override { return count_; }
  bool random_access() const override { return count_ > 0; }

 private:
  void open() {
    try {
      cap_.open(file_, cv::CAP_FFMPEG);
    } catch (const cv::Exception& e) {
      throw Error(file_, "cannot open video: " + e.msg);
    }
    if (!cap_.isOpened())
      throw Error(file_, "cannot open: unreadable, unknown format or corrupt video");
  }

  std::optional<Frame> read_next() {
    cv::Mat m;
    bool ok = false;
    try {
      ok = cap_.read(m);
    } catch (const cv::Exception& e) {
      throw Error::at_frame(file_, pos_, "cannot decode: " + e.msg);
    }
    if (!ok || m.empty()) {
      // The container promised more frames than it delivered: truncated or damaged.
      if (count_ > 0 && pos_ < count_)
        throw Error::at_frame(file_, pos_,
                              "cannot decode: video truncated or corrupt (container lists " +
                                  std::to_string(count_) + " frames)");
      return std::nullopt;
    }
    return make_frame(m, pos_++, file_);
  }

  std::string file_;
  cv::VideoCapture cap_;
  long count_ = -1;
  long pos_ = 0;
  std::optional<Frame> first_;
};

}  // namespace

namespace video {
std::unique_ptr<FrameSource> open_video_source(const std::string& file,
                                               const FrameSourceOptions& opt) {
  return std::make_unique<VideoSource>(file, opt);
}
}  // namespace video

}  // namespace gd
