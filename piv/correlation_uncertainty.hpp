#pragma once
// Per-vector uncertainty from correlation statistics (Wieneke 2015, Meas. Sci. Technol. 26
// 074002; docs/piv.md, "Uncertainty"). When the two windows match at the measured shift, the
// correlation values one pixel either side of the peak, C+ and C−, are equal on average; what
// makes them differ is the sum over pixels of the differences of their products. The spread of
// those per-pixel differences gives σ of C+ − C−, and carrying C± ± σ/2 through the 3-point
// Gaussian fit gives the standard uncertainty of the subpixel position, per axis.
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace gd::piv {

// Windows of side n with top-left (xa, ya) in `a` and (xb, yb) in `b` (CV_32F, as correlated:
// deformed when deforming), and the integer correlation peak (sx, sy). Returns (σ_u, σ_v) in
// px; NaN for an axis where a correlation value involved is not positive.
cv::Point2d correlation_uncertainty(const cv::Mat& a, const cv::Mat& b, int xa, int ya, int xb,
                                    int yb, int n, int sx, int sy);

}  // namespace gd::piv
