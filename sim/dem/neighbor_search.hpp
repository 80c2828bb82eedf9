#pragma once
// How the Verlet list gets (re)built. One implementation (linked cells, cell_verlet_search.hpp);
// the interface keeps the main loop independent of it.
#include "sim/dem/contact_history.hpp"
#include "sim/dem/neighbor_list.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/walls.hpp"

namespace gd::sim {

class NeighborSearch {
 public:
  virtual ~NeighborSearch() = default;
  // True when some particle moved more than half the skin since the last build, i.e. a pair
  // not in the list might now touch.
  virtual bool needs_rebuild(const System& s, const NeighborList& nl, int threads) const = 0;
  // Builds `nl` for `s`, may reorder `s` (and then carries `history`, keyed by id, over).
  virtual void build(System& s, const WallSet& walls, const ContactHistory& history,
                     NeighborList& nl, int threads = 1) = 0;
};

}  // namespace gd::sim
