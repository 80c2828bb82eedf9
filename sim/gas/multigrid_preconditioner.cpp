#include "sim/gas/multigrid_preconditioner.hpp"

#include <algorithm>
#include <stdexcept>

namespace gd::sim {

namespace {

constexpr Eigen::Index kCoarsest = 64;

// One half of a red–black Gauss–Seidel sweep, over the rows of one colour of a row-major
// 7-point matrix: a cell of one colour couples only to the other colour, so the half-sweep
// runs in parallel and gives the same bits for any thread count.
void half_sweep(const MultigridPreconditioner::Matrix& a, const Eigen::VectorXd& inv_diag,
                const std::vector<int>& rows, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* val = a.valuePtr();
  const long n = static_cast<long>(rows.size());
#pragma omp parallel for schedule(static) if (n > 4000)
  for (long q = 0; q < n; ++q) {
    const int r = rows[static_cast<std::size_t>(q)];
    double s = b[r];
    for (int k = outer[r]; k < outer[r + 1]; ++k)
      if (inner[k] != r) s -= val[k] * x[inner[k]];
    x[r] = s * inv_diag[r];
  }
}

void red_black_sweep(const MultigridPreconditioner::Matrix& a, const Eigen::VectorXd& inv_diag,
                     const std::array<std::vector<int>, 2>& colour, const Eigen::VectorXd& b,
                     Eigen::VectorXd& x, bool red_first) {
  for (const int c : {red_first ? 0 : 1, red_first ? 1 : 0})
    half_sweep(a, inv_diag, colour[static_cast<std::size_t>(c)], b, x);
}

// (i + j + k) mod 2 of cell r on a grid of the given dims.
int parity(const std::array<int, 3>& d, int r) {
  return (r % d[0] + (r / d[0]) % d[1] + r / (d[0] * d[1])) % 2;
}

}  // namespace

void MultigridPreconditioner::build_hierarchy(Matrix a) {
  if (static_cast<Eigen::Index>(dims_[0]) * dims_[1] * dims_[2] != a.rows())
    throw std::logic_error("multigrid preconditioner: the grid does not match the matrix");
  levels_.clear();
  std::array<int, 3> d = dims_;
  Level fine;
  fine.a = std::move(a);
  fine.dims = d;
  levels_.push_back(std::move(fine));
  while (true) {
    Level& f = levels_.back();
    const std::array<int, 3> c{(d[0] + 1) / 2, (d[1] + 1) / 2, (d[2] + 1) / 2};
    const long nc = static_cast<long>(c[0]) * c[1] * c[2];
    if (f.a.rows() <= kCoarsest || nc == f.a.rows()) break;
    f.coarse_of.resize(static_cast<std::size_t>(f.a.rows()));
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i)
          f.coarse_of[static_cast<std::size_t>(i + d[0] * (j + d[1] * k))] =
              i / 2 + c[0] * (j / 2 + c[1] * (k / 2));
    // The coarse pattern: every pair of aggregates a fine entry connects.
    std::vector<Eigen::Triplet<double, int>> t;
    t.reserve(static_cast<std::size_t>(f.a.nonZeros()));
    for (int r = 0; r < f.a.rows(); ++r)
      for (Matrix::InnerIterator it(f.a, r); it; ++it)
        t.emplace_back(f.coarse_of[static_cast<std::size_t>(r)],
                       f.coarse_of[static_cast<std::size_t>(it.col())], 0.0);
    Level next;
    next.a.resize(nc, nc);
    next.a.setFromTriplets(t.begin(), t.end());
    next.a.makeCompressed();
    next.dims = c;
    f.coarse_slot.resize(static_cast<std::size_t>(f.a.nonZeros()));
    for (int r = 0; r < f.a.rows(); ++r)
      for (int q = f.a.outerIndexPtr()[r]; q < f.a.outerIndexPtr()[r + 1]; ++q) {
        const int cr = f.coarse_of[static_cast<std::size_t>(r)];
        const int cc = f.coarse_of[static_cast<std::size_t>(f.a.innerIndexPtr()[q])];
        const int* first = next.a.innerIndexPtr() + next.a.outerIndexPtr()[cr];
        const int* last = next.a.innerIndexPtr() + next.a.outerIndexPtr()[cr + 1];
        f.coarse_slot[static_cast<std::size_t>(q)] =
            static_cast<int>(std::lower_bound(first, last, cc) - next.a.innerIndexPtr());
      }
    d = c;
    levels_.push_back(std::move(next));
  }
  for (Level& l : levels_) {
    // The fine level's colours hold this rank's columns only (all of them on one rank).
    const bool fine = &l == &levels_.front() && levels_.size() > 1;
    const int i0 = fine ? cols_.begin() : 0, i1 = fine ? cols_.end() : l.dims[0];
    for (int k = 0; k < l.dims[2]; ++k)
      for (int j = 0; j < l.dims[1]; ++j)
        for (int i = i0; i < i1; ++i)
          l.colour[static_cast<std::size_t>((i + j + k) % 2)].push_back(
              i + l.dims[0] * (j + l.dims[1] * k));
    // Red–black smoothing needs every coupling to join the two colours (a 7-point operator,
    // which ½ Pᵀ A P of one stays); anything else would race in the parallel half-sweeps.
    for (int r = 0; r < l.a.rows(); ++r)
      for (Matrix::InnerIterator it(l.a, r); it; ++it)
        if (it.col() != r && parity(l.dims, r) == parity(l.dims, static_cast<int>(it.col())))
          throw std::logic_error("multigrid preconditioner: not a 7-point operator on the grid");
    l.x.setZero(l.a.rows());
    l.b.setZero(l.a.rows());
    l.res.setZero(l.a.rows());
  }
  coarse_.analyzePattern(Eigen::SparseMatrix<double>(levels_.back().a));
}

void MultigridPreconditioner::compute_values() {
  // The values: ½ Pᵀ A P level by level (the header says why ½).
  for (std::size_t l = 0; l + 1 < levels_.size(); ++l) {
    const Level& f = levels_[l];
    Matrix& ac = levels_[l + 1].a;
    double* cv = ac.valuePtr();
    std::fill(cv, cv + ac.nonZeros(), 0.0);
    const double* fv = f.a.valuePtr();
    const int* outer = f.a.outerIndexPtr();
    if (l == 0) {
      // This rank's fine rows (its columns' are the only ones assembled here) make its coarse
      // rows whole, in the order of one rank: a coarse row sums its children's rows only.
      cols_.for_own([&](long first, long last) {
        for (int q = outer[first]; q < outer[last]; ++q)
          cv[f.coarse_slot[static_cast<std::size_t>(q)]] += 0.5 * fv[q];
      });
      share_rows(1, cv, true);
    } else {
      for (std::size_t q = 0; q < f.coarse_slot.size(); ++q) cv[f.coarse_slot[q]] += 0.5 * fv[q];
    }
  }
  // With one level its solve is the direct one, which needs every rank's rows.
  if (levels_.size() == 1) share_rows(0, levels_.front().a.valuePtr(), true);
  for (Level& l : levels_) {
    l.inv_diag = l.a.diagonal().cwiseInverse();
    bool finite = true;
    if (&l == &levels_.front() && levels_.size() > 1)
      cols_.for_own([&](long first, long last) {
        finite = finite && l.inv_diag.segment(first, last - first).allFinite();
      });
    else
      finite = l.inv_diag.allFinite();
    if (!finite) {
      info_ = Eigen::NumericalIssue;
      return;
    }
  }
  coarse_.factorize(Eigen::SparseMatrix<double>(levels_.back().a));
  info_ = coarse_.info();
}

void MultigridPreconditioner::share_rows(std::size_t l, double* v, bool matrix_values) const {
  if (!cols_.divided()) return;
  const Level& L = levels_[l];
  const int nx = L.dims[0];
  const long rows = static_cast<long>(L.dims[1]) * L.dims[2];
  const int* outer = L.a.outerIndexPtr();
  // Level 1's columns are the halves of level 0's (even ranges: coarse cells are whole).
  const auto each_row = [&](int rank, auto&& f) {
    int b = cols_.begin_of(rank), e = cols_.end_of(rank);
    if (l == 1) {
      b /= 2;
      e = (e + 1) / 2;
    }
    for (long r = 0; r < rows; ++r)
      for (int i = b; i < e; ++i) f(r * nx + i);
  };
  std::vector<double> mine;
  if (cols_.comm().rank() <= cols_.last())
    each_row(cols_.comm().rank(), [&](long row) {
      if (matrix_values)
        mine.insert(mine.end(), v + outer[row], v + outer[row + 1]);
      else
        mine.push_back(v[row]);
    });
  const std::vector<double> all = cols_.comm().all_gather(mine);
  std::size_t at = 0;
  for (int k = 0; k <= cols_.last(); ++k)
    each_row(k, [&](long row) {
      if (matrix_values)
        for (int q = outer[row]; q < outer[row + 1]; ++q) v[q] = all[at++];
      else
        v[row] = all[at++];
    });
}

void MultigridPreconditioner::sweep_fine(bool red_first, bool halo_after) const {
  const Level& L = levels_.front();
  const std::size_t first = red_first ? 0 : 1;
  half_sweep(L.a, L.inv_diag, L.colour[first], L.b, L.x);
  cols_.halo(L.x.data());  // the other colour's rows next door read this one's edge columns
  half_sweep(L.a, L.inv_diag, L.colour[1 - first], L.b, L.x);
  if (halo_after) cols_.halo(L.x.data());
}

void MultigridPreconditioner::fine_cycle() const {
  const Level& L = levels_.front();
  if (levels_.size() == 1) {
    share_rows(0, L.b.data(), false);
    L.x = coarse_.solve(L.b);
    return;
  }
  L.x.setZero();
  sweep_fine(true, true);
  const int* outer = L.a.outerIndexPtr();
  const int* inner = L.a.innerIndexPtr();
  const double* val = L.a.valuePtr();
  const Level& C = levels_[1];
  C.b.setZero();
  cols_.for_own([&](long first, long last) {
    for (long r = first; r < last; ++r) {
      double ax = 0;
      for (int q = outer[r]; q < outer[r + 1]; ++q) ax += val[q] * L.x[inner[q]];
      C.b[L.coarse_of[static_cast<std::size_t>(r)]] += L.b[r] - ax;
    }
  });
  share_rows(1, C.b.data(), false);
  cycle(1);
  cols_.for_own([&](long first, long last) {
    for (long r = first; r < last; ++r) L.x[r] += C.x[L.coarse_of[static_cast<std::size_t>(r)]];
  });
  cols_.halo(L.x.data());
  sweep_fine(false, false);
}

void MultigridPreconditioner::cycle(std::size_t l) const {
  if (l == 0) {
    fine_cycle();
    return;
  }
  const Level& L = levels_[l];
  if (l + 1 == levels_.size()) {
    L.x = coarse_.solve(L.b);
    return;
  }
  L.x.setZero();
  red_black_sweep(L.a, L.inv_diag, L.colour, L.b, L.x, true);
  L.res.noalias() = L.b - L.a * L.x;
  const Level& C = levels_[l + 1];
  C.b.setZero();
  for (Eigen::Index r = 0; r < L.res.size(); ++r)
    C.b[L.coarse_of[static_cast<std::size_t>(r)]] += L.res[r];
  cycle(l + 1);
  for (Eigen::Index r = 0; r < L.x.size(); ++r)
    L.x[r] += C.x[L.coarse_of[static_cast<std::size_t>(r)]];
  red_black_sweep(L.a, L.inv_diag, L.colour, L.b, L.x, false);
}

MultigridPreconditioner::Vector MultigridPreconditioner::solve(const Vector& r) const {
  if (levels_.empty()) return r;
  levels_.front().b = r;
  cycle(0);
  return levels_.front().x;
}

}  // namespace gd::sim
