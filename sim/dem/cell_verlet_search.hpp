#pragma once
// Linked cells + Verlet list with a skin (docs/architecture.md, Layout: dem/neighbor). On each
// build the particles are binned into cells of edge ≥ 2 R_max + skin and re-sorted by cell (thin
// axis fastest, vertical slowest), so that neighbors sit close in memory; pairs within R_i + R_j +
// skin enter the half list. The build is deterministic: particles within a cell keep their previous
// relative order, and cells and stencils are visited in a fixed order.
#include <cstdint>
#include <vector>

#include "sim/dem/neighbor_search.hpp"

namespace gd::sim {

class CellVerletSearch : public NeighborSearch {
 public:
  explicit CellVerletSearch(double skin) : skin_(skin) {}
  bool needs_rebuild(const System& s, const NeighborList& nl, int threads) const override;
  void build(System& s, const WallSet& walls, const ContactHistory& history, NeighborList& nl,
             int threads = 1) override;

 private:
  double skin_;
  std::vector<std::int32_t> cell_, order_, cell_start_;
};

}  // namespace gd::sim
