#pragma once
// Domain decomposition of the particles over MPI ranks (docs/parallel.md): slabs along x (the
// bed's width), cut at every neighbour-list rebuild at the x-quantiles of the particles so that
// each rank owns about as many; each rank also holds ghosts, copies of the particles other ranks
// own within 2 R_max + skin of its slab. Between rebuilds the ghost set is fixed and only their
// x, v and ω are refreshed (each step, after the drift); ownership changes (migration) only at
// rebuilds, and a migrating particle takes its contact histories along.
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
  // Where the cuts are [m] (size() + 1 values, ±infinity at the ends), for the report.
  std::vector<double> cuts() const;

 private:
  int bin(double x) const;
  int owner(double x) const;
  // The ranks [first, last] that need particle x as owner or ghost.
  void ranks_near(double x, int& first, int& last) const;
  Communicator comm_;
  Box box_;
  double lo_ = 0, hi_ = 1, margin_ = 0;
  int bins_ = 1;
  std::vector<int> bin_cut_;  // rank r owns bins [bin_cut_[r], bin_cut_[r + 1])
  std::vector<std::vector<std::int32_t>> send_, recv_;  // local indices, per rank
  std::size_t ghost_count_ = 0;
  long migrated_ = 0;
  bool distributed_ = false;
};

}  // namespace gd::sim
