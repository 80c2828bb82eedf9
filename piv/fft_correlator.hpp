#pragma once
// Normalised cross-correlation of two interrogation windows through FFTW3 (docs/architecture.md,
// PIV: "correlation of mean-subtracted windows via zero-padded FFT (linear, not circular),
// normalised" as MATPIV's xcorrf2 divided by N·M·σ_A·σ_B).
//
// MATPIV pads to 2N; every lag it ever looks at lies within |s| <= N/2 (peak search, 7x7
// box, SNR region), and the circular correlation of windows padded to P equals the linear one
// for |s| <= P − N. Padding to P = the smallest FFT-friendly size >= 1.5·N therefore gives
// MATPIV's values exactly on those lags at about half the cost.
//
// FFTW's planner is not thread-safe: the plans are made once here (under a lock) and then
// executed from any number of threads with the new-array interface, each thread with its own
// Workspace (buffers from fftwf_malloc, so their alignment matches the planning arrays).
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace gd::piv {

enum class CorrelationMode { Linear, Circular };

class FftCorrelator {
 public:
  FftCorrelator(int window, CorrelationMode mode);
  ~FftCorrelator();
  FftCorrelator(const FftCorrelator&) = delete;
  FftCorrelator& operator=(const FftCorrelator&) = delete;

  // Per-thread buffers; cheap to keep, not to make (allocate once per thread and pass).
  class Workspace {
   public:
    Workspace(Workspace&&) noexcept;
    Workspace& operator=(Workspace&&) noexcept;
    ~Workspace();

   private:
    friend class FftCorrelator;
    Workspace(int window, int padded);
    struct Buffers;
    std::unique_ptr<Buffers> b_;
  };
  Workspace workspace() const { return Workspace(n_, p_); }

  int window() const { return n_; }
  int padded() const { return p_; }
  CorrelationMode mode() const { return mode_; }

  // Copies the window with top-left (x, y) of a CV_32F image into slot A (0) or B (1), mean
  // subtracted and zero-padded; returns the window's sample standard deviation (MATLAB's std,
  // N−1 normalised). 0 means a blank window that cannot be correlated.
  double load(Workspace& ws, int slot, const cv::Mat& image32f, int x, int y) const;
  // Correlates the loaded windows: afterwards value(ws, sx, sy) is the normalised correlation
  // at lag (sx, sy), i.e. how well B shifted back by (sx, sy) matches A; the peak lies at the
  // displacement of B relative to A.
  void correlate(Workspace& ws, double std_a, double std_b) const;
  float value(const Workspace& ws, int sx, int sy) const;
  // The correlation plane row for lag sy: element sx >= 0 at [sx], sx < 0 at [padded() + sx].
  const float* row(const Workspace& ws, int sy) const;

  // Range of lags searched for the peak (MATPIV: R(0.5N+2 : 1.5N−3) of its 2N−1 plane, i.e.
  // s in [−(N/2 − 3), N/2 − 2]) and for the secondary peak of the SNR (R(0.5N : 1.5N−1)).
  int peak_lag_min() const { return -(n_ / 2 - 3); }
  int peak_lag_max() const { return n_ / 2 - 2; }
  int snr_lag_min() const { return -(n_ / 2 - 1); }
  int snr_lag_max() const { return n_ / 2; }

 private:
  int n_, p_;
  CorrelationMode mode_;
  struct Plans;
  std::unique_ptr<Plans> plans_;
};

// Smallest n >= at_least of the form 2^a 3^b 5^c (sizes FFTW transforms fastest).
int fft_friendly_size(int at_least);

}  // namespace gd::piv
