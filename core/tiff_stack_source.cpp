// A multi-page TIFF: one page per frame, read one page at a time so long stacks stream. The
// directory chain is walked first, because a truncated stack otherwise just looks shorter;
// libtiff decodes the pages (core/tiff_file), the codec plugin the rare layouts it leaves out.
#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/tiff_file.hpp"
#include "core/video_backend.hpp"

namespace gd {

namespace {

class TiffStackSource final : public FrameSource {
 public:
  TiffStackSource(std::string file, const FrameSourceOptions& opt)
      : FrameSource(file, opt.fps), file_(std::move(file)) {
    pages_ = tiff_page_count(file_);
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
  Frame load(long i) {
    TiffPage p = read_tiff_page(file_, i);
    if (p.unsupported) {
      try {
        p.read = video_backend().read_image(file_, i);
      } catch (const Error& e) {
        throw Error::at_frame(file_, i, std::string("cannot decode: ") + e.what());
      }
    }
    if (p.read.image.empty())
      throw Error::at_frame(
          file_, i,
          "cannot decode page: " +
              (p.read.error.empty() ? std::string("corrupt or truncated TIFF") : p.read.error));
    return make_frame(p.read.image, i, file_);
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
