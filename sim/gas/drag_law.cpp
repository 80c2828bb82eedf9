#include "sim/gas/drag_law.hpp"

#include "core/error.hpp"
#include "sim/gas/koch_hill_drag.hpp"
#include "sim/gas/schiller_naumann_drag.hpp"

namespace gd::sim {

std::unique_ptr<DragLaw> make_drag_law(const std::string& name) {
  if (name == "koch_hill") return std::make_unique<KochHillDrag>();
  if (name == "schiller_naumann") return std::make_unique<SchillerNaumannDrag>();
  throw Error("gas.drag", "unknown drag law \"" + name + "\" (koch_hill, schiller_naumann)");
}

}  // namespace gd::sim
