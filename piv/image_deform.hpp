#pragma once
// Image resampling for window deformation: A'(x) = A(x − d(x)/2), B'(x) = B(x + d(x)/2)
// (symmetric, second-order accurate in the displacement gradient), with bilinear or cubic
// B-spline interpolation (Unser 1999, IEEE Signal Proc. Mag. 16(6): prefilter with the pole
// √3 − 2, then the cubic B-spline basis; mirror boundaries).
#include <opencv2/core/mat.hpp>

namespace gd::piv {

enum class ImageInterpolation { Bilinear, BSpline };

// Cubic B-spline coefficients of a CV_32F image (same size, CV_32F).
cv::Mat bspline_coefficients(const cv::Mat& image32f, int threads);

// Samples `image32f` at (x + sign·dx/2, y + sign·dy/2) for every pixel; dx, dy CV_32F.
// For B-spline, pass the coefficients from bspline_coefficients() as `source`.
cv::Mat deform_half(const cv::Mat& source, const cv::Mat& dx, const cv::Mat& dy, double sign,
                    ImageInterpolation interp, int threads);

}  // namespace gd::piv
