#pragma once
// Fit of the splitting angle α(y_h) = k1·exp(−k2·y_h) + α_asym (Metzger et al., II.A) by
// Levenberg–Marquardt (Eigen's unsupported NonLinearOptimization module), started from the
// best linear fit over a grid of k2 values. Standard errors come from the Jacobian at the
// optimum, cov = (JᵀJ)⁻¹·s² with s² = SSE/(n − 3).
//
// A fit that does not converge, is ill-conditioned, shows no fall (k1 ≤ 0, or within 3
// standard errors of 0), or whose data do not reach the asymptote (fewer than `min_decay_lengths`
// decay lengths covered) is reported as not converged, with the reason, and with no α_asym: an
// extrapolated asymptote is not a measurement.
#include <span>

#include "tracking/settings.hpp"
#include "tracking/track_types.hpp"

namespace gd::tracking {

FitResult fit_splitting_angle(std::span<const double> y_mm, std::span<const double> alpha_deg,
                              const FitSettings& settings);

}  // namespace gd::tracking
