#pragma once
// One multigrid V-cycle as the preconditioner of Eigen's ConjugateGradient for the pressure
// equation (docs/gas-solver.md, "Pressure solve"). Incomplete Cholesky needs ≈ 130 iterations
// on the paper's 80 × 120 × 2 grid, and the count grows with the grid's side; a V-cycle keeps
// it near ten for any size.
//
// The hierarchy follows the gas grid: each level merges 2 × 2 × 2 cells (fewer along a side
// already one cell thick), the coarse operator is ½ Pᵀ A P with P the piecewise-constant
// prolongation. Summing the fine face coefficients across a coarse face and halving them is
// the 7-point operator rediscretized on the doubled cells with face-averaged Γ (for every
// side that is coarsened, the coarse face area grows 4× or 2× as its spacing grows 2× or
// the other sides stay), so the ½ is not a tuning factor. Smoothing is one red–black
// Gauss–Seidel sweep before the coarse correction and its adjoint (black–red) after, which keeps
// the preconditioner symmetric, as CG needs, and threads without changing a bit; the coarsest
// level (≤ 64 cells) is solved directly.
//
// On several ranks (sim/gas/gas_columns.hpp) the fine level is divided: each rank smooths its
// own columns, exchanging the edge columns with its neighbours after every half-sweep, and
// restricts its residual to its coarse cells (whole, the columns being even); the coarse
// levels, 1/8 of the fine one, are then shared and cycled by every rank alike. The bits are
// those of one rank: a half-sweep reads only the other colour, and every sum keeps its order.
#include <algorithm>
#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "sim/gas/gas_columns.hpp"

namespace gd::sim {

class MultigridPreconditioner {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  using Vector = Eigen::VectorXd;
  using StorageIndex = int;
  enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic };

  MultigridPreconditioner() = default;
  // The cell layout of the matrix rows: index i + nx (j + ny k).
  void set_grid(std::array<int, 3> dims) { set_columns(GasColumns(dims)); }
  // The same, divided over ranks: this rank's rows of every vector are its columns', and only
  // they are valid in solve()'s argument and result.
  void set_columns(GasColumns cols) {
    dims_ = cols.dims();
    cols_ = std::move(cols);
    levels_.clear();
  }
  int levels() const { return static_cast<int>(levels_.size()); }

  // Eigen's preconditioner interface (ConjugateGradient calls these).
  template <typename M>
  MultigridPreconditioner& analyzePattern(const M&) {
    return *this;
  }
  template <typename M>
  MultigridPreconditioner& factorize(const M& m) {
    // The gas's pattern never changes: then only the values are copied.
    if (!levels_.empty() && levels_.front().a.rows() == m.rows() &&
        levels_.front().a.nonZeros() == m.nonZeros() && m.isCompressed())
      std::copy(m.valuePtr(), m.valuePtr() + m.nonZeros(), levels_.front().a.valuePtr());
    else
      build_hierarchy(Matrix(m));
    compute_values();
    return *this;
  }
  template <typename M>
  MultigridPreconditioner& compute(const M& m) {
    return factorize(m);
  }
  Eigen::Index rows() const { return levels_.empty() ? 0 : levels_.front().a.rows(); }
  Eigen::Index cols() const { return rows(); }
  Eigen::ComputationInfo info() const { return info_; }
  // z = B r for one V-cycle B ≈ A⁻¹.
  Vector solve(const Vector& r) const;

 private:
  struct Level {
    Matrix a;
    Vector inv_diag;
    std::array<int, 3> dims{};
    std::vector<int> coarse_of;              // this level's cell → the next level's cell
    std::vector<int> coarse_slot;            // this level's nonzero → the next level's nonzero
    std::array<std::vector<int>, 2> colour;  // rows with (i + j + k) even, odd
    mutable Vector x, b, res;                // scratch of solve()
  };
  void build_hierarchy(Matrix a);  // the levels' patterns, for a new fine pattern
  void compute_values();           // the coarse operators and the coarse factorization
  void cycle(std::size_t l) const;
  void fine_cycle() const;  // level 0, divided over the ranks
  // A red–black sweep of this rank's fine rows, the edge columns exchanged after the first
  // half (and after the second with halo_after).
  void sweep_fine(bool red_first, bool halo_after) const;
  // Every rank's rows of level l ≤ 1 (their matrix values, or a vector over the level) into
  // every rank's copy.
  void share_rows(std::size_t l, double* v, bool matrix_values) const;

  std::array<int, 3> dims_{0, 0, 0};
  GasColumns cols_;
  std::vector<Level> levels_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> coarse_;
  Eigen::ComputationInfo info_ = Eigen::Success;
};

}  // namespace gd::sim
