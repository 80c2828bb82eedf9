#include "sim/gas/drag_factory.hpp"

#include "core/error.hpp"
#include "core/suggest.hpp"
#include "sim/gas/koch_hill_drag.hpp"
#include "sim/gas/schiller_naumann_drag.hpp"

namespace gd::sim {

const std::vector<std::string>& drag_law_names() {
  static const std::vector<std::string> names{"koch_hill", "schiller_naumann"};
  return names;
}

std::unique_ptr<DragLaw> make_drag_law(const std::string& name) {
  if (name == "koch_hill") return std::make_unique<KochHillDrag>();
  if (name == "schiller_naumann") return std::make_unique<SchillerNaumannDrag>();
  throw Error("gas.drag",
              "unknown drag law \"" + name + "\" (known: " + quoted_names(drag_law_names()) + ")");
}

}  // namespace gd::sim
