// Video output through OpenCV's FFmpeg backend (FFV1 lossless, mp4v) or OpenCV's own MJPEG
// encoder, which honours the quality setting (FFmpeg's ignores it) but takes colour only.
#include <algorithm>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"
#include "core/video_plugin_api.hpp"

namespace gd::video {

namespace {

class VideoSink final : public FrameSink {
 public:
  VideoSink(const std::filesystem::path& file, const FrameSinkOptions& opt)
      : out_(file, AtomicPath::Kind::File, true, opt.outputs), opt_(opt) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    codec_ = opt.codec.empty() ? ((ext == ".mp4" || ext == ".mov") ? "mp4v" : "ffv1") : opt.codec;
  }

  void write(const cv::Mat& m) override {
    const std::string where = out_.final_path().string();
    if (m.empty() || m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3))
      throw Error(where, "video frames must be 8-bit grey or 8-bit BGR colour");
    if (!writer_.isOpened()) open(m);
    if (m.size() != size_ || m.type() != type_)
      throw Error(where, "frame " + std::to_string(n_) + " differs in size or type from the first");
    const cv::Mat* frame = &m;
    if (pad_ != cv::Size()) {
      // libx264 codes 4:2:0 chroma, which needs even sizes: without this it silently crops the
      // last row or column; the copy repeats it instead, so no pixel of the frame is lost.
      cv::copyMakeBorder(m, padded_, 0, pad_.height, 0, pad_.width, cv::BORDER_REPLICATE);
      frame = &padded_;
    }
    if (mjpg_ && frame->channels() == 1) {
      cv::cvtColor(*frame, bgr_, cv::COLOR_GRAY2BGR);
      writer_.write(bgr_);
    } else {
      writer_.write(*frame);
    }
    ++n_;
  }

  void commit() override {
    if (n_ == 0) throw Error(out_.final_path().string(), "no frames to write");
    writer_.release();
    // OpenCV's writer drops write errors: check the file system, then that the container
    // opens again and holds every frame (a truncated AVI loses its index).
    const std::string where = out_.final_path().string();
    if (const auto why = diagnose_write_failure(out_.partial()); !why.empty())
      throw Error(where, why);
    sync_file_checked(out_.partial(), where);
    {
      cv::VideoCapture check(out_.partial().string(), mjpg_ ? cv::CAP_ANY : cv::CAP_FFMPEG);
      if (!check.isOpened()) throw Error(where, "the written video does not open again");
      const double frames = check.get(cv::CAP_PROP_FRAME_COUNT);
      if (codec_ != "mp4v" && frames > 0 && static_cast<long>(frames + 0.5) != n_)
        throw Error(where, "the written video holds " + std::to_string(static_cast<long>(frames)) +
                               " of " + std::to_string(n_) + " frames");
    }
    out_.commit();
  }
  long written() const override { return n_; }

 private:
  void open(const cv::Mat& first) {
    const int fourcc = codec_ == "ffv1"   ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                       : codec_ == "mjpg" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                       : codec_ == "mp4v" ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                       : codec_ == "h264" ? cv::VideoWriter::fourcc('a', 'v', 'c', '1')
                                          : -1;
    if (fourcc < 0)
      throw Error(out_.final_path().string(),
                  "unknown codec '" + codec_ + "' (ffv1, mjpg, mp4v, h264)");
    if (codec_ == "h264") pad_ = {first.cols % 2, first.rows % 2};
    mjpg_ = codec_ == "mjpg";
    const bool colour = mjpg_ || first.channels() == 3;
    writer_.open(out_.partial().string(), mjpg_ ? cv::CAP_OPENCV_MJPEG : cv::CAP_FFMPEG, fourcc,
                 opt_.fps, first.size() + pad_, colour);
    if (!writer_.isOpened())
      throw Error(out_.final_path().string(), "cannot open video writer (codec " + codec_ + ")");
    if (mjpg_) writer_.set(cv::VIDEOWRITER_PROP_QUALITY, opt_.mjpg_quality);
    size_ = first.size();
    type_ = first.type();
  }

  AtomicPath out_;
  FrameSinkOptions opt_;
  std::string codec_;
  cv::VideoWriter writer_;
  cv::Size size_;
  int type_ = -1;
  cv::Mat bgr_, padded_;
  cv::Size pad_;  // rows and columns added to reach the codec's even size (H.264)
  bool mjpg_ = false;
  long n_ = 0;
};

}  // namespace

std::unique_ptr<FrameSink> create_video_sink(const std::filesystem::path& path,
                                             const FrameSinkOptions& opt) {
  return std::make_unique<VideoSink>(path, opt);
}

}  // namespace gd::video
