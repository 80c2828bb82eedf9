// An image sequence: one file per frame (folder, printf pattern, glob or explicit list).
#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/image_file.hpp"

namespace gd {

namespace {

class ImageListSource final : public FrameSource {
 public:
  ImageListSource(std::vector<std::string> files, std::string name, const FrameSourceOptions& opt,
                  std::vector<long> numbers)
      : FrameSource(std::move(name), opt.fps),
        files_(std::move(files)),
        numbers_(std::move(numbers)) {
    if (files_.empty()) throw Error(name_, "empty sequence");
    if (!numbers_.empty() && numbers_.size() != files_.size())
      throw Error(name_, "internal: one frame number per file is needed");
    first_ = load(0);  // fixes the sequence's size and depth, fails early on a bad first file
  }

  std::optional<Frame> next() override {
    if (next_ >= size()) return std::nullopt;
    if (next_ == 0 && first_) {
      ++next_;
      return std::exchange(first_, std::nullopt);
    }
    return load(next_++);
  }

  Frame at(long index) override {
    if (index < 0 || index >= size())
      throw Error::at_frame(name_, index,
                            "out of range (sequence has " + std::to_string(size()) + " frames)");
    return load(index);
  }

  long size() const override { return static_cast<long>(files_.size()); }
  bool random_access() const override { return true; }

 private:
  Frame load(long i) {
    const std::string& file = files_[static_cast<std::size_t>(i)];
    const long number = numbers_.empty() ? i : numbers_[static_cast<std::size_t>(i)];
    ImageRead r = read_image(file);
    if (r.image.empty() && !r.error.empty())
      throw Error::at_frame(file, number, "cannot decode: " + r.error);
    return make_frame(std::move(r.image), number, file);
  }

  std::vector<std::string> files_;
  std::vector<long> numbers_;
  std::optional<Frame> first_;
  long next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_image_list(std::vector<std::string> files, std::string name,
                                             const FrameSourceOptions& opt,
                                             std::vector<long> numbers) {
  return std::make_unique<ImageListSource>(std::move(files), std::move(name), opt,
                                           std::move(numbers));
}

}  // namespace gd
