#include "core/frame_sink_factory.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"
#include "core/png_codec.hpp"
#include "core/tiff_file.hpp"
#include "core/video_backend.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

// Image files take 8- or 16-bit grey and 8-bit BGR (overlays).
// Every frame of one output has the first frame's size and type, as a clip must.
class FrameChecker {
 public:
  void check(const cv::Mat& m, const std::string& where, long index) {
    const bool grey = m.channels() == 1 && (m.depth() == CV_8U || m.depth() == CV_16U);
    const bool bgr = m.channels() == 3 && m.depth() == CV_8U;
    if (m.empty() || !(grey || bgr))
      throw Error(where, "frames must be 8/16-bit grey or 8-bit BGR");
    if (type_ < 0) {
      type_ = m.type();
      size_ = m.size();
    } else if (m.type() != type_ || m.size() != size_) {
      throw Error(where,
                  "frame " + std::to_string(index) + " differs in size or type from the first");
    }
  }

 private:
  int type_ = -1;
  cv::Size size_;
};

class PngSequenceSink final : public FrameSink {
 public:
  PngSequenceSink(const fs::path& dir, OutputSet* set)
      : out_(dir, AtomicPath::Kind::Directory, false, set) {}
  void write(const cv::Mat& m) override {
    checker_.check(m, out_.final_path().string(), n_);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05ld.png", n_);
    // Encoded in memory and written through checked calls, so a full disk is an error.
    png_ = encode_png(m, (out_.final_path() / name).string());
    write_file_checked(out_.partial() / name,
                       std::string_view(reinterpret_cast<const char*>(png_.data()), png_.size()),
                       (out_.final_path() / name).string());
    ++n_;
  }
  void commit() override { out_.commit(); }
  long written() const override { return n_; }

 private:
  AtomicPath out_;
  FrameChecker checker_;
  std::vector<unsigned char> png_;
  long n_ = 0;
};

// The stack is held until commit (one libtiff pass writes it, and a failed write leaves only the
// partial); use a PNG sequence or a video for long clips.
class TiffStackSink final : public FrameSink {
 public:
  TiffStackSink(const fs::path& file, OutputSet* set)
      : out_(file, AtomicPath::Kind::File, true, set) {}
  void write(const cv::Mat& m) override {
    checker_.check(m, out_.final_path().string(), static_cast<long>(pages_.size()));
    pages_.push_back(m.clone());
  }
  void commit() override {
    if (pages_.empty()) throw Error(out_.final_path().string(), "no frames to write");
    const std::string where = out_.final_path().string();
    write_tiff_stack(out_.partial(), pages_, where);
    // libtiff's errors on a full disk do not all reach its return values: read it back.
    long pages = 0;
    try {
      pages = tiff_page_count(out_.partial().string());
    } catch (const Error&) {
      pages = -1;
    }
    if (pages != static_cast<long>(pages_.size()))
      throw Error(where,
                  write_failure_reason(out_.partial(), 0, "the written TIFF stack is incomplete"));
    sync_file_checked(out_.partial(), where);
    out_.commit();
  }
  long written() const override { return static_cast<long>(pages_.size()); }

 private:
  AtomicPath out_;
  FrameChecker checker_;
  std::vector<cv::Mat> pages_;
};

}  // namespace

std::unique_ptr<FrameSink> create_frame_sink(const fs::path& path, const FrameSinkOptions& opt) {
  const std::string s = path.string();
  if (s.empty()) throw Error("output", "empty output path");
  if (s.back() == '/' || !path.has_extension())
    return std::make_unique<PngSequenceSink>(path, opt.outputs);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".tif" || ext == ".tiff") return std::make_unique<TiffStackSink>(path, opt.outputs);
  return video_backend().create_sink(path, opt);
}

}  // namespace gd
