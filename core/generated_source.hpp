#pragma once
// A FrameSource over frames computed on demand (the synthetic clips of data_samples and the
// tests): any frame, in any order, each one exactly what `render(i)` draws.
#include <functional>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "core/frame_source.hpp"

namespace gd {

class GeneratedSource final : public FrameSource {
 public:
  using Render = std::function<cv::Mat(long index)>;
  // 8-bit frames of `size`, `frames` of them at `fps`.
  GeneratedSource(std::string name, double fps, cv::Size size, long frames, Render render)
      : FrameSource(std::move(name), fps), frames_(frames), render_(std::move(render)) {
    size_ = size;
    depth_ = CV_8U;
  }
  std::optional<Frame> next() override {
    if (next_ >= frames_) return std::nullopt;
    return at(next_++);
  }
  Frame at(long i) override {
    if (i < 0 || i >= frames_) throw Error(name_, "frame out of range");
    return make_frame(render_(i), i, name_);
  }
  long size() const override { return frames_; }
  bool random_access() const override { return true; }

 private:
  long frames_;
  Render render_;
  long next_ = 0;
};

}  // namespace gd
