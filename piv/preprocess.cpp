#include "piv/preprocess.hpp"

#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_source.hpp"

namespace gd::piv {

void validate(const PreprocessSettings& s) {
  if (s.clahe_tile < 0 || (s.clahe_tile > 0 && s.clahe_tile < 8))
    throw Error("--clahe", "the tile size must be at least 8 px (0: off), got " +
                               std::to_string(s.clahe_tile));
  if (!(s.clahe_clip > 0 && std::isfinite(s.clahe_clip)))
    throw Error("--clahe-clip", "must be a finite number > 0");
  if (!(s.highpass_sigma >= 0 && std::isfinite(s.highpass_sigma)))
    throw Error("--highpass", "σ must be a finite number of px > 0 (0: off)");
  if (!(s.cap_sigma > 0 && std::isfinite(s.cap_sigma)))
    throw Error("--cap-sigma", "must be a finite number > 0");
}

BackgroundMode parse_background(const std::string& text) {
  if (text == "none" || text.empty()) return BackgroundMode::None;
  if (text == "min") return BackgroundMode::Min;
  if (text == "mean") return BackgroundMode::Mean;
  throw Error("--background", "expected min, mean or none, got '" + text + "'");
}

const char* background_name(BackgroundMode m) {
  switch (m) {
    case BackgroundMode::Min:
      return "min";
    case BackgroundMode::Mean:
      return "mean";
    case BackgroundMode::None:
      break;
  }
  return "none";
}

nlohmann::json describe(const PreprocessSettings& s) {
  return {{"background", background_name(s.background)},
          {"clahe_tile_px", s.clahe_tile},
          {"clahe_clip", s.clahe_clip},
          {"highpass_sigma_px", s.highpass_sigma},
          {"cap", s.cap},
          {"cap_sigma", s.cap_sigma}};
}

cv::Mat sequence_background(FrameSource& src, BackgroundMode mode, long first, long stride,
                            long last) {
  if (mode == BackgroundMode::None) return {};
  cv::Mat acc, as_double;
  int type = -1;
  long n = 0;
  while (auto f = src.next()) {
    if (f->index < first || (f->index - first) % stride != 0) continue;
    if (last >= 0 && f->index > last) break;
    const cv::Mat& img = f->image;
    if (acc.empty()) {
      type = img.type();
      if (mode == BackgroundMode::Min)
        acc = img.clone();
      else
        img.convertTo(acc, CV_64F);
    } else {
      if (img.size() != acc.size() || img.type() != type)
        throw Error(src.name(), "frame " + std::to_string(f->index) +
                                    " differs in size or depth from the first (background)");
      if (mode == BackgroundMode::Min) {
        cv::min(acc, img, acc);
      } else {
        img.convertTo(as_double, CV_64F);
        acc += as_double;
      }
    }
    ++n;
  }
  if (n == 0) throw Error(src.name(), "no frames for the background");
  if (mode == BackgroundMode::Min) return acc;
  cv::Mat out;
  acc.convertTo(out, type, 1.0 / static_cast<double>(n));
  return out;
}

Preprocessor::Preprocessor(PreprocessSettings s, cv::Mat background)
    : s_(s), background_(std::move(background)) {
  validate(s_);
  if (s_.background != BackgroundMode::None && background_.empty())
    throw Error("--background", "no background image");
}

namespace {

// Median and σ of the intensities (OpenCV's histogram for the median).
std::pair<double, double> median_sigma(const cv::Mat& img) {
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  const int bins = img.depth() == CV_8U ? 256 : 65536;
  const float range[] = {0.0f, static_cast<float>(bins)};
  const float* ranges[] = {range};
  cv::Mat hist;
  const int channels[] = {0};
  cv::calcHist(&img, 1, channels, cv::Mat(), hist, 1, &bins, ranges);
  const double half = 0.5 * static_cast<double>(img.total());
  double acc = 0;
  int m = 0;
  for (; m < bins; ++m) {
    acc += hist.at<float>(m);
    if (acc >= half) break;
  }
  return {static_cast<double>(m), sd[0]};
}

}  // namespace

cv::Mat Preprocessor::apply(const cv::Mat& frame) const {
  cv::Mat img = frame;
  if (s_.background != BackgroundMode::None) {
    if (background_.size() != frame.size() || background_.type() != frame.type())
      throw Error("--background", "the background differs in size or depth from the frame");
    cv::Mat out;
    cv::subtract(img, background_, out);  // saturates at 0
    img = out;
  }
  if (s_.clahe_tile > 0) {
    // OpenCV takes the number of tiles; PIVlab users give the tile size in px.
    const cv::Size grid(std::max(1, (img.cols + s_.clahe_tile - 1) / s_.clahe_tile),
                        std::max(1, (img.rows + s_.clahe_tile - 1) / s_.clahe_tile));
    const auto clahe = cv::createCLAHE(s_.clahe_clip, grid);
    cv::Mat out;
    clahe->apply(img, out);
    img = out;
  }
  if (s_.highpass_sigma > 0) {
    // The image minus its Gaussian low-pass, negative values clipped (as PIVlab's high-pass).
    cv::Mat low, out;
    cv::GaussianBlur(img, low, cv::Size(), s_.highpass_sigma, s_.highpass_sigma,
                     cv::BORDER_REFLECT);
    cv::subtract(img, low, out);
    img = out;
  }
  if (s_.cap) {
    // Shavit, Lowe & Steinbuck (2007): bright spots (glare, large or overlapping particles)
    // dominate a window's correlation; capping them at median + k·σ lets every particle count.
    const auto [median, sd] = median_sigma(img);
    cv::Mat out;
    cv::min(img, median + s_.cap_sigma * sd, out);
    img = out;
  }
  return img.data == frame.data ? frame.clone() : img;
}

}  // namespace gd::piv
