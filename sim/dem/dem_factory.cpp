#include "sim/dem/dem_factory.hpp"

#include "core/error.hpp"
#include "core/suggest.hpp"
#include "sim/dem/cell_verlet_search.hpp"
#include "sim/dem/contact_traversal.hpp"
#include "sim/dem/dem_settings.hpp"

namespace gd::sim {

const std::vector<std::string>& contact_model_names() {
  // LIGGGHTS' normal models `hertz` and `hooke` (sim/dem/normal_hertz.hpp, normal_hooke.hpp);
  // "hertz_mindlin" is hertz with tangential history, the name DEM users know it by.
  static const std::vector<std::string> names{"hertz_mindlin", "hertz", "hooke"};
  return names;
}

const std::vector<std::string>& tangential_model_names() {
  // LIGGGHTS' tangential models (sim/dem/tangential_history.hpp, tangential_no_history.hpp).
  static const std::vector<std::string> names{"history", "no_history"};
  return names;
}

const std::vector<std::string>& neighbor_search_names() {
  // Linked cells on a grid anchored to the box, then a Verlet list (cell_verlet_search.hpp).
  static const std::vector<std::string> names{"cell_verlet"};
  return names;
}

std::unique_ptr<ContactModel> make_contact_model(const DemSettings& s) {
  const bool reset = s.history_reset == HistoryReset::Separation;
  const bool history = s.tangential_model == "history";
  if (!history && s.tangential_model != "no_history")
    throw Error("contact.tangential", "unknown tangential model \"" + s.tangential_model +
                                          "\" (known: " + quoted_names(tangential_model_names()) +
                                          ")");
  if (s.contact_model == "hertz_mindlin" && !history)
    throw Error("contact.tangential", "\"hertz_mindlin\" has tangential history; for \"" +
                                          s.tangential_model + "\" use contact.model = \"hertz\"");
  if (s.contact_model == "hertz_mindlin" || s.contact_model == "hertz") {
    if (history) return std::make_unique<HertzMindlinHistory>(reset, s.law);
    return std::make_unique<HertzNoHistory>(reset, s.law);
  }
  if (s.contact_model == "hooke") {
    if (!(s.law.characteristic_velocity > 0))
      throw Error("contact.characteristic_velocity",
                  "contact.model = \"hooke\" needs a characteristic velocity > 0 [m/s]");
    if (history) return std::make_unique<HookeHistory>(reset, s.law);
    return std::make_unique<HookeNoHistory>(reset, s.law);
  }
  throw Error("contact.model", "unknown contact law \"" + s.contact_model +
                                   "\" (known: " + quoted_names(contact_model_names()) + ")");
}

std::unique_ptr<NeighborSearch> make_neighbor_search(const DemSettings& s, Communicator comm) {
  if (s.neighbor_search == "cell_verlet")
    return std::make_unique<CellVerletSearch>(s.skin, s.box, comm);
  throw Error("neighbor.search", "unknown neighbour search \"" + s.neighbor_search +
                                     "\" (known: " + quoted_names(neighbor_search_names()) + ")");
}

}  // namespace gd::sim
