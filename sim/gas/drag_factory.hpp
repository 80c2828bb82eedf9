#pragma once
// Picks the drag closure `gas.drag` names (one file per law, drag_law.hpp's interface).
#include <memory>
#include <string>
#include <vector>

#include "sim/gas/drag_law.hpp"

namespace gd::sim {

// The names make_drag_law knows, for validation and messages.
const std::vector<std::string>& drag_law_names();
// "koch_hill" or "schiller_naumann"; anything else throws gd::Error naming gas.drag.
std::unique_ptr<DragLaw> make_drag_law(const std::string& name);

}  // namespace gd::sim
