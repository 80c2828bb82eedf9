#pragma once
// Linked cells + Verlet list with a skin (docs/architecture.md, Layout: dem/neighbor). On each
// build the particles are binned into cells of edge ≥ 2 R_max + skin and re-sorted by cell (thin
// axis fastest, vertical slowest), so that neighbors sit close in memory; pairs within R_i + R_j +
// skin enter the half list.
//
// The order is canonical: the grid is anchored to the container box (strays go to its edge
// cells), R_max is the maximum over all ranks, and particles are sorted by (cell, id). So the
// order of any subset of the particles, e.g. one rank's owned particles and ghosts, is their
// relative order in the one-rank run, each particle's pairs are visited in the same order, and
// its force is the same sum in the same order: results do not depend on the rank count
// (docs/parallel.md). Pairs of two ghosts and the walls of ghosts are left out.
#include <cstdint>
#include <vector>

#include "sim/dem/neighbor_search.hpp"
#include "sim/parallel/communicator.hpp"

namespace gd::sim {

class CellVerletSearch : public NeighborSearch {
 public:
  // Without a box (all zero) the grid covers the particles' extent over all ranks instead.
  explicit CellVerletSearch(double skin, Box box = {}, Communicator comm = {})
      : skin_(skin), box_(box), comm_(comm) {}
  bool needs_rebuild(const System& s, const NeighborList& nl, int threads) const override;
  void build(System& s, const WallSet& walls, const ContactHistory& history, NeighborList& nl,
             int threads = 1) override;

 private:
  double skin_;
  Box box_;
  Communicator comm_;
  std::vector<std::int32_t> cell_, order_, cell_start_;
};

}  // namespace gd::sim
