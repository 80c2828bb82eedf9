// The pressure equation's multigrid preconditioner (sim/gas/multigrid_preconditioner.hpp):
// on 7-point operators shaped like the gas's (face coefficients varying by 100× as ε²/A does
// between bed and freeboard, a Dirichlet row at the outlet) it is symmetric and positive, PCG
// with it reaches the direct solution, and its iteration count does not grow with the grid as
// incomplete Cholesky's does.
#include <gtest/gtest.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <array>
#include <random>

#include "sim/gas/multigrid_preconditioner.hpp"

namespace {

using gd::sim::MultigridPreconditioner;
using Matrix = MultigridPreconditioner::Matrix;

// A random SPD 7-point operator on nx × ny × nz cells: face coefficients drawn log-uniformly
// in [0.01, 1] (a "bed" of small ones below y < ny/2 when `layered`), p = 0 beyond the top.
Matrix operator_on(std::array<int, 3> n, unsigned seed, bool layered) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(std::log(0.01), 0.0);
  const auto id = [&](int i, int j, int k) { return i + n[0] * (j + n[1] * k); };
  const int cells = n[0] * n[1] * n[2];
  std::vector<double> diag(static_cast<std::size_t>(cells), 0.0);
  std::vector<Eigen::Triplet<double, int>> t;
  const auto link = [&](int a, int b, double c) {
    t.emplace_back(a, b, -c);
    t.emplace_back(b, a, -c);
    diag[static_cast<std::size_t>(a)] += c;
    diag[static_cast<std::size_t>(b)] += c;
  };
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const double scale = layered && j < n[1] / 2 ? 0.05 : 1.0;
        const auto c = [&] { return scale * std::exp(u(rng)); };
        if (i + 1 < n[0]) link(id(i, j, k), id(i + 1, j, k), c());
        if (j + 1 < n[1]) link(id(i, j, k), id(i, j + 1, k), c());
        if (k + 1 < n[2]) link(id(i, j, k), id(i, j, k + 1), c());
        if (j + 1 == n[1]) diag[static_cast<std::size_t>(id(i, j, k))] += 2 * c();
      }
  for (int r = 0; r < cells; ++r) t.emplace_back(r, r, diag[static_cast<std::size_t>(r)]);
  Matrix a(cells, cells);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  return a;
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

struct Solve {
  int iterations;
  double error_vs_direct;
};

template <typename Cg>
Solve solve_with(Cg& cg, const Matrix& a, const Eigen::VectorXd& b) {
  cg.setTolerance(1e-10);
  cg.setMaxIterations(5000);
  cg.compute(a);
  const Eigen::VectorXd x = cg.solve(b);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> direct(a);
  const Eigen::VectorXd xd = direct.solve(b);
  return {static_cast<int>(cg.iterations()), (x - xd).norm() / xd.norm()};
}

Solve multigrid_pcg(std::array<int, 3> n, unsigned seed, bool layered) {
  const Matrix a = operator_on(n, seed, layered);
  Eigen::ConjugateGradient<Matrix, Eigen::Lower, MultigridPreconditioner> cg;
  cg.preconditioner().set_grid(n);
  return solve_with(cg, a, random_vector(a.rows(), seed + 100));
}

Solve ic_pcg(std::array<int, 3> n, unsigned seed) {
  const Matrix a = operator_on(n, seed, true);
  Eigen::ConjugateGradient<
      Matrix, Eigen::Lower,
      Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>
      cg;
  return solve_with(cg, a, random_vector(a.rows(), seed + 100));
}

TEST(Multigrid, PreconditionerIsSymmetricAndPositive) {
  for (const std::array<int, 3> n :
       {std::array<int, 3>{80, 120, 2}, {33, 17, 3}, {1, 50, 1}, {8, 12, 2}}) {
    const Matrix a = operator_on(n, 11, true);
    MultigridPreconditioner m;
    m.set_grid(n);
    m.compute(a);
    ASSERT_EQ(m.info(), Eigen::Success);
    for (unsigned s = 0; s < 5; ++s) {
      const Eigen::VectorXd v = random_vector(a.rows(), 200 + s),
                            w = random_vector(a.rows(), 300 + s);
      const double vbw = v.dot(m.solve(w)), wbv = w.dot(m.solve(v));
      EXPECT_NEAR(vbw, wbv, 1e-10 * (std::abs(vbw) + std::abs(wbv)))
          << n[0] << "x" << n[1] << "x" << n[2];
      EXPECT_GT(v.dot(m.solve(v)), 0) << n[0] << "x" << n[1] << "x" << n[2];
    }
  }
}

TEST(Multigrid, PcgReachesTheDirectSolutionOnManyGrids) {
  // Sizes: the paper's grid, the CI bed's, odd sides, one cell thick, a column.
  for (const std::array<int, 3> n : {std::array<int, 3>{80, 120, 2},
                                     {8, 12, 2},
                                     {33, 17, 3},
                                     {41, 61, 1},
                                     {1, 50, 1},
                                     {5, 7, 4}})
    for (const unsigned seed : {3u, 4u})
      for (const bool layered : {false, true}) {
        const Solve s = multigrid_pcg(n, seed, layered);
        EXPECT_LT(s.error_vs_direct, 1e-8) << n[0] << "x" << n[1] << "x" << n[2];
        // From zero to 1e-10 on uncorrelated face coefficients (rougher than any ε field):
        // 34–40 here, against ≈ 1,400 for incomplete Cholesky on the 80 × 120 × 2 grid.
        EXPECT_LE(s.iterations, 50) << n[0] << "x" << n[1] << "x" << n[2];
      }
}

TEST(Multigrid, IterationsDoNotGrowWithTheGridAsIncompleteCholeskys) {
  const Solve mg_small = multigrid_pcg({40, 60, 2}, 5, true);
  const Solve mg_large = multigrid_pcg({160, 240, 2}, 5, true);
  const Solve ic_small = ic_pcg({40, 60, 2}, 5);
  const Solve ic_large = ic_pcg({160, 240, 2}, 5);
  // Four times the side: IC's count about quadruples (condition number ∝ side²), a V-cycle's
  // stays within a few iterations.
  EXPECT_LE(mg_large.iterations, mg_small.iterations + 6);
  EXPECT_GT(ic_large.iterations, 2 * ic_small.iterations);
  EXPECT_LT(4 * mg_large.iterations, ic_large.iterations);
}

}  // namespace
