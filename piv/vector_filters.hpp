#pragma once
// Outlier tests on a vector grid. Missing vectors are NaN in u and v; each test looks at the
// grid as given and returns which present vectors it rejects (1) — the caller decides what to
// do with them (MATPIV sets them NaN, then naninterp fills them).
#include <vector>

namespace gd::piv {

using Rejects = std::vector<char>;

// MATPIV globfilt(…, k): outside mean ± k·std in u or in v (std N−1 normalised).
Rejects global_outliers(const std::vector<double>& u, const std::vector<double>& v, double k);

// MATPIV localfilt(…, k, 'median', 3): a vector is rejected when u or v lies outside the median
// of its (up to) 8 neighbours ± k·σ, σ being MATLAB's std of the neighbours taken as complex
// numbers u + iv, i.e. sqrt(var u + var v). Needs at least 2 neighbours.
Rejects local_median_outliers(int nx, int ny, const std::vector<double>& u,
                              const std::vector<double>& v, double k);

// Normalised median test (Westerweel & Scarano 2005, Exp. Fluids 39:1096), 3x3 neighbourhood:
// r = |U0 − Um| / (rm + ε) per component, Um the neighbours' median, rm the median of the
// neighbours' |Ui − Um|; rejected when r > threshold in u or in v. Needs at least 2 neighbours.
Rejects normalized_median_outliers(int nx, int ny, const std::vector<double>& u,
                                   const std::vector<double>& v, double threshold, double epsilon);

// Sets u = v = NaN where rejected; returns how many were newly removed.
std::size_t remove(const Rejects& r, std::vector<double>& u, std::vector<double>& v);

}  // namespace gd::piv
