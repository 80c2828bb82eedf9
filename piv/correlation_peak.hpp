#pragma once
// Peak of a correlation plane: integer location in MATPIV's search range, subpixel estimate
// from the 3 points around it in x and in y, peak height and signal-to-noise ratio
// (docs/architecture.md, PIV: "3-point Gaussian subpixel in x and y, SNR = peak / highest value
// outside a 7×7 box around it, peak height").
#include "piv/fft_correlator.hpp"

namespace gd::piv {

enum class SubpixelMethod {
  Gaussian,   // ln-parabola through 3 points; falls back to the centroid where a value is <= 0
  Parabolic,  // parabola through 3 points
  Centroid,   // 3-point centre of mass
  None,       // integer peak only (MATPIV's intermediate passes)
};

struct CorrelationPeak {
  bool found = false;
  int ix = 0, iy = 0;     // integer lag of the maximum
  double dx = 0, dy = 0;  // subpixel lag (displacement of B relative to A) [px]
  double height = 0;      // normalised correlation at the maximum
  double snr = 0;         // height / highest value outside the 7x7 box (inf if that is <= 0)
};

struct PeakOptions {
  SubpixelMethod subpixel = SubpixelMethod::Gaussian;
  // Divide the 3-point values by the overlap fraction (1 − |sx|/N)(1 − |sy|/N) of the lag
  // before the fit: the zero-padded (linear) correlation is the true one weighted by that
  // triangle, which pulls subpixel estimates towards zero by ~2σ²/N (about 0.02 px for
  // 32 px windows). MATPIV does not correct it; see the README for the measured effect.
  bool overlap_weight_correction = true;
  bool want_snr = true;
};

CorrelationPeak find_peak(const FftCorrelator& c, const FftCorrelator::Workspace& ws,
                          const PeakOptions& opt);

// The 3-point estimators on their own (offset of the true peak from the middle sample).
double subpixel_offset(double left, double centre, double right, SubpixelMethod m);

}  // namespace gd::piv
