#pragma once
// The gas grid divided over the ranks of a decomposed run (docs/parallel.md, "The gas"): each
// rank owns a range of x-columns of cells, [begin, end), an even number of them (the multigrid
// pressure solve merges cells in pairs along x, so a coarse cell never straddles two ranks),
// and does the solver's work for those: the explicit terms, the assembly, its rows of the
// pressure solve, the correction. Every rank keeps the whole grid's arrays (19,200 cells at
// the paper's bed: the work divides, the memory need not), and after each CFD step the ranks
// hand each other their columns, so that every rank can give its particles, wherever they are,
// the gas of their cell. Inside the pressure solve only the one column on either side of a
// rank's range travels (halo), between neighbours.
//
// Nothing here depends on the rank count in its bits: a rank computes its columns exactly as
// one rank computes them, and a sum over cells (the CG's dot products) is a sum of per-column
// partial sums taken in column order whichever rank made them.
#include <array>
#include <vector>

#include "sim/parallel/communicator.hpp"

namespace gd::sim {

class GasColumns {
 public:
  GasColumns() = default;
  // All columns on one rank (the serial world).
  explicit GasColumns(std::array<int, 3> dims) : GasColumns(dims, Communicator{}) {}
  // The columns of a grid of `dims` cells divided over comm's ranks: pairs of columns split
  // evenly; with more ranks than pairs, the ranks past the last pair hold none.
  GasColumns(std::array<int, 3> dims, Communicator comm);

  const Communicator& comm() const { return comm_; }
  const std::array<int, 3>& dims() const { return dims_; }
  int begin() const { return begin_of(comm_.rank()); }
  int end() const { return end_of(comm_.rank()); }
  int begin_of(int rank) const;
  int end_of(int rank) const;
  // The ranks 0..last() hold columns.
  int last() const { return last_; }
  bool divided() const { return comm_.parallel(); }
  // The end of this rank's x-faces: faces [begin, face_end) are its, the boundary face nx
  // being the last rank's.
  int face_end() const { return end() == dims_[0] ? dims_[0] + 1 : end(); }

  // The neighbours' edge columns of the cell vector x into x's columns begin − 1 and end.
  void halo(double* x) const;
  // Every rank's own entries of an array laid out as rows of `row_length` along x (cells:
  // nx, x-faces: nx + 1, y- and z-faces: nx), rows × row_length values, into every rank's
  // copy. `faces_x`: the last rank also has the boundary x-face.
  void share(std::vector<double>& a, int row_length, bool faces_x) const;
  // Σ a_r b_r over the cells owned here and on the other ranks: per-column partial sums in
  // row order, added in column order (the same bits for any division).
  double dot(const double* a, const double* b) const;
  // f(first, last) for each run of this rank's cells that is contiguous in memory (one per
  // row of cells).
  template <class F>
  void for_own(F&& f) const {
    const int b = begin(), e = end();
    if (b >= e) return;
    const long rows = static_cast<long>(dims_[1]) * dims_[2];
    for (long r = 0; r < rows; ++r) f(r * dims_[0] + b, r * dims_[0] + e);
  }

 private:
  std::array<int, 3> dims_{0, 0, 0};
  Communicator comm_;
  int pairs_ = 0, last_ = 0;
  mutable std::vector<double> send_l_, send_r_, recv_l_, recv_r_, partial_;
};

}  // namespace gd::sim
