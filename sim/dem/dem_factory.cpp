#include "sim/dem/dem_factory.hpp"

#include "core/error.hpp"
#include "sim/dem/cell_verlet_search.hpp"
#include "sim/dem/hertz_mindlin.hpp"
#include "sim/dem/simulation.hpp"

namespace gd::sim {

std::string quoted_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "\"" : ", \"") + n + "\"";
  return s;
}

const std::vector<std::string>& contact_model_names() {
  // LIGGGHTS' `gran model hertz tangential history` (sim/dem/hertz_mindlin.hpp).
  static const std::vector<std::string> names{"hertz_mindlin"};
  return names;
}

const std::vector<std::string>& neighbor_search_names() {
  // Linked cells on a grid anchored to the box, then a Verlet list (cell_verlet_search.hpp).
  static const std::vector<std::string> names{"cell_verlet"};
  return names;
}

std::unique_ptr<ContactModel> make_contact_model(const DemSettings& s) {
  if (s.contact_model == "hertz_mindlin")
    return std::make_unique<HertzMindlinHistory>(s.history_reset == HistoryReset::Separation);
  throw Error("contact.model", "unknown contact law \"" + s.contact_model +
                                   "\" (known: " + quoted_names(contact_model_names()) + ")");
}

std::unique_ptr<NeighborSearch> make_neighbor_search(const DemSettings& s) {
  if (s.neighbor_search == "cell_verlet") return std::make_unique<CellVerletSearch>(s.skin, s.box);
  throw Error("neighbor.search", "unknown neighbour search \"" + s.neighbor_search +
                                     "\" (known: " + quoted_names(neighbor_search_names()) + ")");
}

}  // namespace gd::sim
