#pragma once
// Image pre-processing before correlation, the filters PIVlab users expect (docs/piv.md,
// "Pre-processing"), all from OpenCV: background subtraction (the minimum or mean frame of the
// sequence), CLAHE, a Gaussian high-pass and intensity capping. Applied to both frames of every
// pair, in that order, at the frames' bit depth.
#include <string>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core/mat.hpp>

namespace gd {
class FrameSource;
}

namespace gd::piv {

enum class BackgroundMode { None, Min, Mean };

struct PreprocessSettings {
  BackgroundMode background = BackgroundMode::None;
  int clahe_tile = 0;           // CLAHE tile size [px]; 0 off
  double clahe_clip = 2.0;      // CLAHE contrast limit (OpenCV's clipLimit)
  double highpass_sigma = 0.0;  // σ [px] of the Gaussian subtracted; 0 off
  bool cap = false;             // cap intensities at median + cap_sigma·σ
  double cap_sigma = 2.0;

  bool any() const {
    return background != BackgroundMode::None || clahe_tile > 0 || highpass_sigma > 0 || cap;
  }
};

// gd::Error naming the option for a value out of range.
void validate(const PreprocessSettings& s);
BackgroundMode parse_background(const std::string& text);  // "none", "min", "mean"
const char* background_name(BackgroundMode m);
nlohmann::json describe(const PreprocessSettings& s);

// The background of a sequence: per pixel the minimum or mean over every frame `src` gives
// (one pass, two frame-sized buffers, never all frames). Frames of another size than the first
// are a gd::Error naming the source.
cv::Mat sequence_background(FrameSource& src, BackgroundMode mode, long first = 0, long stride = 1,
                            long last = -1);

class Preprocessor {
 public:
  // `background`: the sequence_background() for s.background (ignored when None).
  Preprocessor(PreprocessSettings s, cv::Mat background = {});
  // A new image of the same size and type (8- or 16-bit grey).
  cv::Mat apply(const cv::Mat& frame) const;
  const PreprocessSettings& settings() const { return s_; }

 private:
  PreprocessSettings s_;
  cv::Mat background_;
};

}  // namespace gd::piv
