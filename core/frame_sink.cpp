#include "core/frame_sink.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/atomic_path.hpp"
#include "core/error.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

void check_grey(const cv::Mat& m, const std::string& where, bool allow16) {
  if (m.empty() || m.channels() != 1 || (m.depth() != CV_8U && !(allow16 && m.depth() == CV_16U)))
    throw Error(where,
                allow16 ? "frames must be 8- or 16-bit grey" : "video frames must be 8-bit grey");
}

class PngSequenceSink final : public FrameSink {
 public:
  explicit PngSequenceSink(const fs::path& dir) : out_(dir, AtomicPath::Kind::Directory) {}
  void write(const cv::Mat& m) override {
    check_grey(m, out_.final_path().string(), true);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05ld.png", n_);
    if (!cv::imwrite((out_.partial() / name).string(), m))
      throw Error((out_.final_path() / name).string(), "cannot write");
    ++n_;
  }
  void commit() override { out_.commit(); }
  long written() const override { return n_; }

 private:
  AtomicPath out_;
  long n_ = 0;
};

// OpenCV 4.6 has no page-at-a-time TIFF writer, so the stack is held until commit; use a PNG
// sequence or a video for long clips.
class TiffStackSink final : public FrameSink {
 public:
  explicit TiffStackSink(const fs::path& file) : out_(file, AtomicPath::Kind::File, true) {}
  void write(const cv::Mat& m) override {
    check_grey(m, out_.final_path().string(), true);
    pages_.push_back(m.clone());
  }
  void commit() override {
    if (pages_.empty()) throw Error(out_.final_path().string(), "no frames to write");
    if (!cv::imwritemulti(out_.partial().string(), pages_))
      throw Error(out_.final_path().string(), "cannot write TIFF stack");
    out_.commit();
  }
  long written() const override { return static_cast<long>(pages_.size()); }

 private:
  AtomicPath out_;
  std::vector<cv::Mat> pages_;
};

class VideoSink final : public FrameSink {
 public:
  VideoSink(const fs::path& file, const FrameSinkOptions& opt)
      : out_(file, AtomicPath::Kind::File, true), opt_(opt) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    codec_ = opt.codec.empty() ? ((ext == ".mp4" || ext == ".mov") ? "mp4v" : "ffv1") : opt.codec;
  }
  void write(const cv::Mat& m) override {
    check_grey(m, out_.final_path().string(), false);
    if (!writer_.isOpened()) {
      const int fourcc = codec_ == "ffv1"   ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                         : codec_ == "mjpg" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                         : codec_ == "mp4v" ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                                            : -1;
      if (fourcc < 0) throw Error(out_.final_path().string(), "unknown codec '" + codec_ + "'");
      // MJPG goes through OpenCV's own encoder, which honours the quality setting (FFmpeg's
      // ignores it); it takes colour frames only.
      mjpg_ = codec_ == "mjpg";
      writer_.open(out_.partial().string(), mjpg_ ? cv::CAP_OPENCV_MJPEG : cv::CAP_FFMPEG, fourcc,
                   opt_.fps, m.size(), mjpg_);
      if (!writer_.isOpened())
        throw Error(out_.final_path().string(), "cannot open video writer (codec " + codec_ + ")");
      if (mjpg_) writer_.set(cv::VIDEOWRITER_PROP_QUALITY, opt_.mjpg_quality);
      size_ = m.size();
    }
    if (m.size() != size_) throw Error(out_.final_path().string(), "frame size changed mid-video");
    if (mjpg_) {
      cv::cvtColor(m, bgr_, cv::COLOR_GRAY2BGR);
      writer_.write(bgr_);
    } else {
      writer_.write(m);
    }
    ++n_;
  }
  void commit() override {
    if (n_ == 0) throw Error(out_.final_path().string(), "no frames to write");
    writer_.release();
    out_.commit();
  }
  long written() const override { return n_; }

 private:
  AtomicPath out_;
  FrameSinkOptions opt_;
  std::string codec_;
  cv::VideoWriter writer_;
  cv::Size size_;
  cv::Mat bgr_;
  bool mjpg_ = false;
  long n_ = 0;
};

}  // namespace

std::unique_ptr<FrameSink> create_frame_sink(const fs::path& path, const FrameSinkOptions& opt) {
  const std::string s = path.string();
  if (s.empty()) throw Error("output", "empty output path");
  if (s.back() == '/' || !path.has_extension()) return std::make_unique<PngSequenceSink>(path);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".tif" || ext == ".tiff") return std::make_unique<TiffStackSink>(path);
  return std::make_unique<VideoSink>(path, opt);
}

}  // namespace gd
