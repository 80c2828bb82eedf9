#pragma once
// Domain decomposition of the particles over MPI ranks (docs/parallel.md): a grid of px × py
// blocks, px columns along x (the bed's width) each cut into py rows along y, recut at every
// neighbour-list rebuild at the particles' quantiles (the columns' x-cuts first, then each
// column's own y-cuts), so that each rank owns about as many; px × py is the factorization of
// the rank count with py ≤ px that cuts the bed least (slabs, py = 1, for 2 and 3 ranks). Each
// rank also holds ghosts, copies of the particles other ranks own within 2 R_max + skin of its
// block. Between rebuilds the ghost set is fixed and only their x, v and ω are refreshed (each
// step, after the drift); ownership changes (migration) only at rebuilds, and a migrating
// particle takes its contact histories along.
#include <cstdint>
#include <vector>

#include "sim/dem/contact_history.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/walls.hpp"
#include "sim/parallel/communicator.hpp"

namespace gd::sim {

class Decomposition {
 public:
  Decomposition(Communicator comm, Box box) : comm_(comm), box_(box) {}
  const Communicator& comm() const { return comm_; }

  // Before a build: drops the ghosts, recuts the slabs (for the largest radius `r_max` and
  // `skin`), sends each owned particle to its new owner with the entries of `history` it takes
  // part in (`history` becomes what arrived), and adds the ghosts.
  void redistribute(System& s, ContactHistory& history, double r_max, double skin);
  // After the build (which sorts the particles): the send and receive lists of the refresh.
  void index_ghosts(const System& s);
  // Copies x, v, ω of every owned particle that is a ghost elsewhere to those ranks.
  void refresh(System& s) const;
  std::size_t ghosts() const { return ghost_count_; }
  // Particles this rank handed to another at the rebuilds so far (not the first hand-out).
  long migrated() const { return migrated_; }
  // The grid of blocks: columns along x, rows along y (rank = column × rows + row).
  int columns() const { return px_; }
  int rows() const { return py_; }

 private:
  int xbin(double x) const;
  int ybin(double y) const;
  int column(double x) const;
  int row(int column, double y) const;
  int owner(const Vec3& x) const;
  // The ranks that need the particle at x as owner or ghost, into `out` (cleared first).
  void ranks_near(const Vec3& x, std::vector<int>& out) const;
  Communicator comm_;
  Box box_;
  double lo_ = 0, hi_ = 1, ylo_ = 0, yhi_ = 1, margin_ = 0;
  int px_ = 1, py_ = 1, xbins_ = 1, ybins_ = 1;
  std::vector<int> xcut_;               // column c owns x-bins [xcut_[c], xcut_[c + 1])
  std::vector<std::vector<int>> ycut_;  // its row k owns y-bins [ycut_[c][k], ycut_[c][k + 1])
  std::vector<std::vector<std::int32_t>> send_, recv_;  // local indices, per rank
  std::size_t ghost_count_ = 0;
  long migrated_ = 0;
  bool distributed_ = false;
};

}  // namespace gd::sim
