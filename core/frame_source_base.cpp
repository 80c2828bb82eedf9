// The part of FrameSource every implementation shares, including the video plugin
// (core/video/), which is why it lives apart from open_frames().
#include <unistd.h>

#include <cerrno>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/io_error.hpp"

namespace gd {

Frame FrameSource::make_frame(cv::Mat m, long index, const std::string& file) {
  if (m.empty()) {
    // Say which: a file we may not read is no corrupt file.
    if (::access(file.c_str(), R_OK) != 0 && errno != ENOENT)
      throw Error::at_frame(file, index, "cannot read: " + describe_errno(errno));
    throw Error::at_frame(file, index, "cannot decode: corrupt or truncated");
  }
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    throw Error::at_frame(file, index, "unsupported pixel depth (need 8- or 16-bit)");
  if (m.channels() == 3) {
    cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
  } else if (m.channels() != 1) {
    throw Error::at_frame(file, index, "unsupported channel count " + std::to_string(m.channels()));
  }
  if (depth_ < 0) {
    depth_ = m.depth();
    size_ = m.size();
  } else if (m.size() != size_) {
    throw Error::at_frame(file, index,
                          "frame size " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                              " differs from the first frame's " + std::to_string(size_.width) +
                              "x" + std::to_string(size_.height));
  } else if (m.depth() != depth_) {
    throw Error::at_frame(file, index, "bit depth differs from the first frame's");
  }
  Frame f;
  f.image = m;
  f.index = index;
  if (fps_ > 0) f.time_s = static_cast<double>(index) / fps_;
  return f;
}

}  // namespace gd
