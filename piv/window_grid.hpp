#pragma once
// The window grid lives in core (core/piv_grid.hpp) so that the simulator's ground truth bins on
// the same grid; piv keeps its names.
#include "core/piv_grid.hpp"

namespace gd::piv {
using gd::make_grid;
using gd::WindowGrid;
}  // namespace gd::piv
