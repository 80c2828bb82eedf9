// The plugin's still-image decoder: OpenCV's imgcodecs, for the formats and layouts core does
// not decode itself (core/image_file.hpp).
#include <opencv2/imgcodecs.hpp>

#include "core/video_plugin_api.hpp"

namespace gd::video {

ImageRead read_image_file(const std::string& file, long page) {
  constexpr int kFlags = cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR;
  ImageRead out;
  try {
    if (page < 0) {
      out.image = cv::imread(file, kFlags);
    } else {
      std::vector<cv::Mat> pages;
      if (cv::imreadmulti(file, pages, static_cast<int>(page), 1, kFlags) && !pages.empty())
        out.image = pages.front();
    }
  } catch (const cv::Exception& e) {
    out.error = e.msg;
  }
  return out;
}

}  // namespace gd::video
