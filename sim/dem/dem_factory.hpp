#pragma once
// Picks the DEM modules a scenario names (ExaMiniMD-style module choice, like
// sim/gas/gas_factory.hpp for the gas): the contact law (`contact.model`) and the neighbour
// search (`neighbor.search`); the law is a normal model (`contact.model`) with a tangential one
// (`contact.tangential`). Adding an implementation is one file and one line here.
#include <memory>
#include <string>
#include <vector>

#include "sim/dem/contact_model.hpp"
#include "sim/dem/neighbor_search.hpp"
#include "sim/parallel/communicator.hpp"

namespace gd::sim {

struct DemSettings;

// The names each factory knows, for validation and for messages.
const std::vector<std::string>& contact_model_names();
const std::vector<std::string>& tangential_model_names();
const std::vector<std::string>& neighbor_search_names();

// gd::Error naming the key for a name the factory does not know.
std::unique_ptr<ContactModel> make_contact_model(const DemSettings& settings);
// The search works on the ranks of `comm` (the serial world by default): Simulation calls it
// again when it is given a communicator, so the scenario's choice is the one that runs.
std::unique_ptr<NeighborSearch> make_neighbor_search(const DemSettings& settings,
                                                     Communicator comm = {});

}  // namespace gd::sim
