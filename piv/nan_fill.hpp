#pragma once
// Replacement of missing vectors by interpolation from their neighbours, as MATPIV's
// naninterp(…, 'linear') → naninterp2: missing vectors with the most present neighbours are
// filled first, each with the mean of its present 3x3 neighbours, and the rounds repeat until
// nothing is left that has a present neighbour. Here a round fills all vectors with the
// current highest neighbour count at once from the previous round's values (MATPIV fills them
// one after another), so the result does not depend on scan order.
#include <vector>

namespace gd::piv {

// `frozen` (may be empty): vectors never filled nor used (masked). Returns how many were
// filled; anything left NaN had no present vector connected to it.
std::size_t fill_missing(int nx, int ny, std::vector<double>& u, std::vector<double>& v,
                         const std::vector<char>& frozen = {});

}  // namespace gd::piv
