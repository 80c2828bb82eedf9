#include "piv/particle_image_stats.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace gd::piv {

ParticleImageStats estimate_particle_images(const cv::Mat& frame, const cv::Mat& mask) {
  ParticleImageStats s;
  cv::Mat f;
  frame.convertTo(f, CV_32F);
  // Autocorrelation of the mean-subtracted central crop (at most 512 px square) through
  // OpenCV's DFT. A Gaussian image of e^-2 diameter d has the autocorrelation
  // R(s) ∝ exp(−4 s²/d²), so R(1)/R(2) = exp(12/d²); lags 1 and 2 skip the noise spike at 0.
  const int w = std::min(512, f.cols), h = std::min(512, f.rows);
  const cv::Rect crop((f.cols - w) / 2, (f.rows - h) / 2, w, h);
  cv::Mat c = f(crop).clone();
  c -= cv::mean(c)[0];
  cv::Mat spec, r;
  cv::dft(c, spec, cv::DFT_COMPLEX_OUTPUT);
  cv::mulSpectrums(spec, spec, spec, 0, true);
  cv::idft(spec, r, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  const double r1 = 0.25 * (r.at<float>(0, 1) + r.at<float>(1, 0) + r.at<float>(0, w - 1) +
                            r.at<float>(h - 1, 0));
  const double r2 = 0.25 * (r.at<float>(0, 2) + r.at<float>(2, 0) + r.at<float>(0, w - 2) +
                            r.at<float>(h - 2, 0));
  if (r1 > 0 && r2 > 0 && r1 > r2) s.diameter_px = std::sqrt(12.0 / std::log(r1 / r2));
  // Density: local maxima (3x3, or the particle size when larger) brighter than mean + 2σ, in
  // the same central crop (the whole frame cost 6 % of a Demo3 run; a 512 px square holds
  // thousands of particles at PIV densities) unless the mask leaves too little of it.
  cv::Rect area_rect = crop;
  if (!mask.empty() && cv::countNonZero(mask(crop) == 0) < crop.area() / 4)
    area_rect = cv::Rect(0, 0, f.cols, f.rows);
  const cv::Mat fa = f(area_rect);
  cv::Scalar mean, sd;
  const cv::Mat keep = mask.empty() ? cv::Mat() : cv::Mat(mask(area_rect) == 0);
  cv::meanStdDev(fa, mean, sd, keep);
  const int k = std::max(3, static_cast<int>(std::lround(s.diameter_px)) | 1);
  cv::Mat smooth, dil;
  cv::GaussianBlur(fa, smooth, cv::Size(3, 3), 0.8);
  cv::dilate(smooth, dil, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  cv::Mat peaks = (smooth >= dil) & (smooth > mean[0] + 2 * sd[0]);
  double area = static_cast<double>(fa.total());
  if (!mask.empty()) {
    peaks &= keep;
    area = static_cast<double>(cv::countNonZero(keep));
  }
  s.density_ppp = area > 0 ? cv::countNonZero(peaks) / area : 0.0;
  return s;
}

}  // namespace gd::piv
