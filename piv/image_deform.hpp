#pragma once
// Image resampling for window deformation: A'(x) = A(x − d(x)/2), B'(x) = B(x + d(x)/2)
// (symmetric, second-order accurate in the displacement gradient), with bilinear or cubic
// B-spline interpolation (Unser 1999, IEEE Signal Proc. Mag. 16(6): prefilter with the pole
// √3 − 2, then the cubic B-spline basis; mirror boundaries).
#include <opencv2/core/mat.hpp>

namespace gd::piv {

enum class ImageInterpolation { Bilinear, BSpline, BSpline5 };  // BSpline: cubic; 5: quintic

// In-place cubic B-spline prefilter of n samples (mirror boundary): afterwards the cubic
// B-spline with these coefficients interpolates the original samples.
void bspline_prefilter(double* c, int n);
// The four cubic B-spline weights for taps floor(x) − 1 .. floor(x) + 2 at t = x − floor(x).
void bspline_weights(double t, double w[4]);

// Cubic B-spline coefficients of a CV_32F image (same size, CV_32F).
cv::Mat bspline_coefficients(const cv::Mat& image32f, int threads,
                             ImageInterpolation interp = ImageInterpolation::BSpline);

// Samples `image32f` at (x + sign·dx/2, y + sign·dy/2) for every pixel; dx, dy CV_32F.
// For B-spline, pass the coefficients from bspline_coefficients() as `source`.
cv::Mat deform_half(const cv::Mat& source, const cv::Mat& dx, const cv::Mat& dy, double sign,
                    ImageInterpolation interp, int threads);

}  // namespace gd::piv
