#pragma once
// Multipass PIV (docs/architecture.md, PIV). Default: MATPIV 1.6.1 'multin' (multipassx.m) —
// windows 64,64,32,32 px at 50 % overlap; passes 1..N−1 take the integer correlation peak, then
// globfilt (mean ± 3σ), localfilt (3x3 median, 3σ), naninterp, floor, carry the field to the
// next grid and round it to an integer offset of window B (window A never moves); the last
// pass adds the 3-point Gaussian subpixel peak, SNR and peak height. Post-filters then flag
// and replace outliers. Option: symmetric window deformation instead of the integer offset.
#include <map>
#include <memory>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core/mat.hpp>

#include "piv/correlation_peak.hpp"
#include "piv/fft_correlator.hpp"
#include "piv/image_deform.hpp"
#include "piv/vector_field.hpp"
#include "piv/window_grid.hpp"

namespace gd::piv {

// Applied to the last pass, in this order (MATPIV tutorial: snrfilt, peakfilt, globfilt,
// localfilt, naninterp). A threshold of 0 switches that test off.
struct PostFilterSettings {
  double snr = 1.3;                // MATPIV snrfilt: reject SNR below
  double peak = 0.0;               // MATPIV peakfilt: reject peak height below
  double global = 3.0;             // MATPIV globfilt: outside mean ± k·σ
  double local_median = 0.0;       // MATPIV localfilt 'median' 3x3: beyond median ± k·σ
  double normalized_median = 2.0;  // Westerweel & Scarano (2005) threshold
  double nm_epsilon = 0.1;         // their ε [px]
  bool replace = true;             // interpolate rejected / uncorrelated vectors
};

struct PivSettings {
  std::vector<int> windows{64, 64, 32, 32};  // one window size [px] per pass
  double overlap = 0.5;
  CorrelationMode correlation = CorrelationMode::Linear;
  SubpixelMethod subpixel = SubpixelMethod::Gaussian;
  bool overlap_weight_correction = true;  // see PeakOptions
  bool deform = false;
  ImageInterpolation deform_interpolation = ImageInterpolation::BSpline;  // for the last pass
  // For the deformations before the last pass, which only improve the predictor the last pass
  // corrects: the last pass's interpolation bias is what reaches the vectors (docs/piv.md).
  ImageInterpolation predictor_interpolation = ImageInterpolation::BSpline;
  // The correlation of the deformed passes before the last: their residual displacement is a
  // fraction of a pixel, where circular correlation (OpenPIV's, no zero padding: 2.25× fewer FFT
  // points) finds the same peak; the first pass and the last keep `correlation`.
  CorrelationMode predictor_correlation = CorrelationMode::Linear;
  bool cubic_predictor = true;  // deformation predictor: cubic (true) or bilinear between centres
  int refine = 0;               // extra deformation passes at the last window size
  bool window_mean_predictor = true;    // add the predictor's window mean, not its centre value
  double pass_global = 3.0;             // validation between passes (MATPIV: globfilt 3,
  double pass_local = 3.0;              //   localfilt with validvec = 3)
  double pass_normalized_median = 0.0;  // between passes too (ε from post.nm_epsilon)
  PostFilterSettings post;
  // A last-pass window whose intensity standard deviation is below this fraction of the
  // median window's in both frames holds no particles (a blank region): VectorFlag::NoSignal
  // instead of a vector of noise or one filled from its neighbours. 0: off (MATPIV's way).
  double no_signal_contrast = 0.0;
  int threads = 0;  // 0: OpenMP's default
};

// The `piv` tool's default (docs/piv.md, "Decision"): symmetric window deformation with a cubic
// spline predictor added as its window mean, one refining pass at the last window size, the
// normalised median test between passes and after the last (no global σ filter: a vortex's
// strongest vectors lie beyond mean ± 3σ of a mostly quiet field, so globfilt removes exactly
// them). PivSettings{} itself stays MATPIV 1.6.1 'multin', the paper's method.
PivSettings deformation_settings();
// What `--offset integer` restores for the options the user did not give.
void apply_matpiv_filters(PivSettings& s);

// Checks the settings against a frame size; gd::Error naming the option otherwise.
void validate(const PivSettings& s);

class PivEngine {
 public:
  // `mask`: empty, or CV_8U of frame_size, non-zero = masked. `roi`: empty = whole frame.
  PivEngine(cv::Size frame_size, PivSettings settings, cv::Mat mask = {}, cv::Rect roi = {});
  ~PivEngine();
  PivEngine(const PivEngine&) = delete;
  PivEngine& operator=(const PivEngine&) = delete;

  // One image pair (grey, 8 or 16 bit, frame_size); the displacement of B relative to A.
  VectorField process(const cv::Mat& a, const cv::Mat& b) const;

  const WindowGrid& grid(int pass) const { return grids_.at(pass); }
  const WindowGrid& final_grid() const { return grids_.back(); }
  const PivSettings& settings() const { return s_; }
  cv::Size frame_size() const { return size_; }
  int threads() const { return threads_; }
  // The settings as JSON, for provenance.
  nlohmann::json describe() const;

 private:
  struct PassOutput;
  void run_pass(int pass, const cv::Mat& a, const cv::Mat& b, const std::vector<int>& off_x,
                const std::vector<int>& off_y, const std::vector<double>& pred_x,
                const std::vector<double>& pred_y, const std::vector<char>& no_signal,
                PassOutput& out) const;
  // The last pass's windows without texture in frames a and b (no_signal_contrast).
  std::vector<char> blank_windows(const cv::Mat& a, const cv::Mat& b) const;
  void post_process(PassOutput& out, VectorField& f) const;

  cv::Size size_;
  PivSettings s_;
  cv::Rect roi_;
  int threads_;
  std::vector<WindowGrid> grids_;
  std::vector<std::vector<char>> masked_;  // per pass, per vector
  std::map<std::pair<int, CorrelationMode>, std::unique_ptr<FftCorrelator>> correlators_;
  CorrelationMode mode_of(int pass) const;
};

}  // namespace gd::piv
