// A multi-page TIFF: one page per frame, read one page at a time so long stacks stream.
// libtiff walks the directory chain first (with a per-file error handler), because a
// truncated stack otherwise just looks shorter; OpenCV decodes the pages.
#include <tiffio.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdarg>
#include <cstdio>

#include "core/error.hpp"
#include "core/frame_source.hpp"

namespace gd {

namespace {

struct TiffMessages {
  std::string first_error;
};

int on_tiff_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  auto* m = static_cast<TiffMessages*>(user);
  if (m->first_error.empty()) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    m->first_error = std::string(module ? module : "libtiff") + ": " + buf;
  }
  return 1;
}

int on_tiff_warning(TIFF*, void*, const char*, const char*, va_list) {
  return 1;
}

// Number of pages; Error naming the first page that cannot be reached or read.
long count_pages(const std::string& file) {
  TiffMessages msg;
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(opts, on_tiff_error, &msg);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, on_tiff_warning, &msg);
  TIFF* tif = TIFFOpenExt(file.c_str(), "r", opts);
  TIFFOpenOptionsFree(opts);
  if (!tif)
    throw Error::at_frame(file, 0, "cannot decode: not a readable TIFF (" + msg.first_error + ")");
  long pages = 0;
  do {
    ++pages;
  } while (TIFFReadDirectory(tif) == 1);
  TIFFClose(tif);
  if (!msg.first_error.empty())
    throw Error::at_frame(file, pages,
                          "cannot read page: TIFF truncated or corrupt (" + msg.first_error + ")");
  return pages;
}

class TiffStackSource final : public FrameSource {
 public:
  TiffStackSource(std::string file, const FrameSourceOptions& opt)
      : FrameSource(file, opt.fps), file_(std::move(file)) {
    pages_ = count_pages(file_);
    if (pages_ <= 0) throw Error(file_, "empty sequence: no pages");
    first_ = load(0);
  }

  std::optional<Frame> next() override {
    if (next_ >= pages_) return std::nullopt;
    if (next_ == 0 && first_) {
      ++next_;
      return std::exchange(first_, std::nullopt);
    }
    return load(next_++);
  }

  Frame at(long index) override {
    if (index < 0 || index >= pages_)
      throw Error::at_frame(file_, index,
                            "out of range (stack has " + std::to_string(pages_) + " pages)");
    return load(index);
  }

  long size() const override { return pages_; }
  bool random_access() const override { return true; }

 private:
  static constexpr int kFlags = cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR;

  Frame load(long i) {
    std::vector<cv::Mat> pages;
    bool ok = false;
    try {
      ok = cv::imreadmulti(file_, pages, static_cast<int>(i), 1, kFlags);
    } catch (const cv::Exception& e) {
      throw Error::at_frame(file_, i, "cannot decode: " + e.msg);
    }
    if (!ok || pages.empty())
      throw Error::at_frame(file_, i, "cannot decode page: corrupt or truncated TIFF");
    return make_frame(pages.front(), i, file_);
  }

  std::string file_;
  long pages_ = 0;
  long next_ = 0;
  std::optional<Frame> first_;
};

}  // namespace

std::unique_ptr<FrameSource> open_tiff_stack(const std::string& file,
                                             const FrameSourceOptions& opt) {
  return std::make_unique<TiffStackSource>(file, opt);
}

}  // namespace gd
