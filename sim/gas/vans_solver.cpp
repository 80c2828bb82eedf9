#include "sim/gas/vans_solver.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/gas/multigrid_preconditioner.hpp"

namespace gd::sim {

namespace {

using C3 = std::array<int, 3>;

C3 cell_dims(const GasGrid& g) {
  return {g.nx, g.ny, g.nz};
}

// van Leer's limiter ψ(r) = (r + |r|)/(1 + |r|): second order where the profile is smooth,
// upwind at extrema, so the explicit advection stays bounded.
double tvd_value(double uu, double u_up, double u_down) {
  const double den = u_down - u_up;
  if (std::abs(den) < 1e-300) return u_up;
  const double r = (u_up - uu) / den;
  const double psi = (r + std::abs(r)) / (1 + std::abs(r));
  return u_up + 0.5 * psi * den;
}

}  // namespace

// The pressure equation: a 7-point SPD matrix with a fixed pattern whose coefficients change
// every step; the preconditioner's pattern is analysed once.
struct VansSolver::Pressure {
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  Matrix a;
  std::vector<std::array<int, 7>> slot;  // value index of the diagonal, then −x,+x,−y,+y,−z,+z
  // Lower: the symmetric product from one triangle, which Eigen runs on one thread. Its
  // threaded Lower|Upper product meets a barrier every iteration, and on a loaded machine a
  // descheduled thread made each 90-iteration solve several times slower.
  Eigen::ConjugateGradient<
      Matrix, Eigen::Lower,
      Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::NaturalOrdering<int>>>
      ic;
  MultigridPreconditioner mg;
  bool multigrid = true;
  Eigen::VectorXd b, x, r, z, d, ad;

  FlowStepInfo solve_ic() {
    ic.factorize(a);
    x = ic.solveWithGuess(b, x);
    FlowStepInfo info;
    info.iterations = static_cast<int>(ic.iterations());
    info.solver_error = ic.error();
    return info;
  }
  // Preconditioned CG over this rank's rows (all of them on one rank), Eigen's
  // ConjugateGradient step for step (its stopping rule ‖r‖² < tol² ‖b‖², its iteration count),
  // written out because its dot products must be the columns' (GasColumns::dot: the same bits
  // on any number of ranks) and its products must fetch the neighbours' edge columns: neither
  // Eigen's CG nor PETSc's or hypre's (whose reductions are MPI_Allreduce, in an order that
  // changes with the rank count) does that.
  FlowStepInfo solve_mg(const GasColumns& cols, double tol, int max_iterations) {
    mg.factorize(a);
    const int* outer = a.outerIndexPtr();
    const int* inner = a.innerIndexPtr();
    const double* val = a.valuePtr();
    const auto own = [&](auto&& f) {
      cols.for_own([&](long first, long last) {
        for (long i = first; i < last; ++i) f(i);
      });
    };
    // out = rhs − A v, or A v without rhs, on this rank's rows (v's halo fetched first).
    const auto product = [&](Eigen::VectorXd& v, Eigen::VectorXd& out, const Eigen::VectorXd* rhs) {
      cols.halo(v.data());
      const long n = static_cast<long>(cols.dims()[1]) * cols.dims()[2];
      const int i0 = cols.begin(), i1 = cols.end(), nx = cols.dims()[0];
#pragma omp parallel for schedule(static) if (n * (i1 - i0) > 4000)
      for (long row = 0; row < n; ++row)
        for (long i = row * nx + i0; i < row * nx + i1; ++i) {
          double s = 0;
          for (int q = outer[i]; q < outer[i + 1]; ++q) s += val[q] * v[inner[q]];
          out[i] = rhs ? (*rhs)[i] - s : s;
        }
    };
    const auto n = a.rows();
    r.resize(n);
    d.resize(n);
    ad.resize(n);
    FlowStepInfo info;
    product(x, r, &b);
    const double rhs2 = cols.dot(b.data(), b.data());
    if (rhs2 == 0) {
      own([&](long i) { x[i] = 0; });
      return info;
    }
    const double threshold = std::max(tol * tol * rhs2, std::numeric_limits<double>::min());
    double res2 = cols.dot(r.data(), r.data());
    if (res2 < threshold) {
      info.solver_error = std::sqrt(res2 / rhs2);
      return info;
    }
    z = mg.solve(r);
    own([&](long i) { d[i] = z[i]; });
    double abs_new = cols.dot(r.data(), d.data());
    int it = 0;
    while (it < max_iterations) {
      product(d, ad, nullptr);
      const double alpha = abs_new / cols.dot(d.data(), ad.data());
      own([&](long i) {
        x[i] += alpha * d[i];
        r[i] -= alpha * ad[i];
      });
      res2 = cols.dot(r.data(), r.data());
      if (res2 < threshold) break;
      z = mg.solve(r);
      const double abs_old = abs_new;
      abs_new = cols.dot(r.data(), z.data());
      const double beta = abs_new / abs_old;
      own([&](long i) { d[i] = z[i] + beta * d[i]; });
      ++it;
    }
    info.iterations = it;
    info.solver_error = std::sqrt(res2 / rhs2);
    return info;
  }
};

VansSolver::VansSolver(GasGrid grid, FlowSettings settings)
    : grid_(grid), settings_(settings), pressure_(std::make_unique<Pressure>()) {
  const std::size_t n = grid_.cells();
  eps.assign(n, 1.0);
  eps_old.assign(n, 1.0);
  ksl.assign(n, 0.0);
  us.assign(n, Vec3{});
  p.assign(n, 0.0);
  for (int d = 0; d < 3; ++d) {
    u[static_cast<std::size_t>(d)].assign(grid_.faces(d), 0.0);
    visc_[static_cast<std::size_t>(d)].assign(grid_.faces(d), 0.0);
  }
  // Pattern: every cell couples to its face neighbours inside the grid.
  const C3 n3 = cell_dims(grid_);
  std::vector<Eigen::Triplet<double, int>> t;
  t.reserve(n * 7);
  for (int k = 0; k < n3[2]; ++k)
    for (int j = 0; j < n3[1]; ++j)
      for (int i = 0; i < n3[0]; ++i) {
        const C3 c{i, j, k};
        const auto r = static_cast<int>(grid_.index(i, j, k));
        t.emplace_back(r, r, 1.0);
        for (int d = 0; d < 3; ++d)
          for (int s = -1; s <= 1; s += 2) {
            C3 m = c;
            m[static_cast<std::size_t>(d)] += s;
            if (m[static_cast<std::size_t>(d)] < 0 ||
                m[static_cast<std::size_t>(d)] >= n3[static_cast<std::size_t>(d)])
              continue;
            t.emplace_back(r, static_cast<int>(grid_.index(m[0], m[1], m[2])), 1.0);
          }
      }
  Pressure& ps = *pressure_;
  ps.a.resize(static_cast<int>(n), static_cast<int>(n));
  ps.a.setFromTriplets(t.begin(), t.end());
  ps.a.makeCompressed();
  ps.slot.assign(n, {-1, -1, -1, -1, -1, -1, -1});
  const int* outer = ps.a.outerIndexPtr();
  const int* inner = ps.a.innerIndexPtr();
  const std::array<long, 3> stride{1, n3[0], static_cast<long>(n3[0]) * n3[1]};
  for (std::size_t r = 0; r < n; ++r)
    for (int q = outer[r]; q < outer[r + 1]; ++q) {
      const long delta = static_cast<long>(inner[q]) - static_cast<long>(r);
      if (delta == 0) ps.slot[r][0] = q;
      for (int d = 0; d < 3; ++d) {
        if (delta == -stride[static_cast<std::size_t>(d)])
          ps.slot[r][static_cast<std::size_t>(1 + 2 * d)] = q;
        if (delta == stride[static_cast<std::size_t>(d)])
          ps.slot[r][static_cast<std::size_t>(2 + 2 * d)] = q;
      }
    }
  ps.multigrid = settings_.preconditioner == "multigrid";
  cols_ = GasColumns(n3);
  // Only the chosen solver's preconditioner is analysed (incomplete Cholesky's is not free).
  if (ps.multigrid) {
    ps.mg.set_columns(cols_);
  } else {
    ps.ic.analyzePattern(ps.a);
    ps.ic.setTolerance(settings_.tolerance);
    ps.ic.setMaxIterations(settings_.max_iterations);
  }
  ps.b.setZero(static_cast<int>(n));
  ps.x.setZero(static_cast<int>(n));
}

void VansSolver::distribute(const Communicator& comm) {
  if (cols_.comm().size() == comm.size() && cols_.comm().rank() == comm.rank()) return;
  if (!pressure_->multigrid && comm.parallel())
    throw std::invalid_argument("the incomplete-Cholesky pressure solve runs on one rank only");
  cols_ = GasColumns(cell_dims(grid_), comm);
  pressure_->mg.set_columns(cols_);
}

VansSolver::~VansSolver() = default;
VansSolver::VansSolver(VansSolver&&) noexcept = default;
VansSolver& VansSolver::operator=(VansSolver&&) noexcept = default;

double VansSolver::face_eps(int d, int i, int j, int k) const {
  return face_eps_of(eps, d, i, j, k);
}

double VansSolver::face_eps_of(const std::vector<double>& eps, int d, int i, int j, int k) const {
  C3 c{i, j, k};
  const C3 n3 = cell_dims(grid_);
  const auto du = static_cast<std::size_t>(d);
  if (c[du] == 0) {
    if (d == 1) return 1.0;  // inlet: ε = 1 (TABLE II), so U there is superficial
    return eps[grid_.index(c[0], c[1], c[2])];
  }
  if (c[du] == n3[du]) {
    --c[du];
    return eps[grid_.index(c[0], c[1], c[2])];
  }
  const double hi = eps[grid_.index(c[0], c[1], c[2])];
  --c[du];
  return 0.5 * (hi + eps[grid_.index(c[0], c[1], c[2])]);
}

// Face velocity with the boundary ghosts: beyond a face normal to d, the boundary face's own
// value; tangentially, the inlet is no-slip (fixed (0, U, 0): ghost = −interior), the outlet
// zero-gradient and the full-slip walls mirror the interior (no shear).
double VansSolver::get(int d, int i, int j, int k) const {
  C3 c{i, j, k};
  const C3 n = grid_.face_dims(d);
  double sign = 1;
  for (std::size_t e = 0; e < 3; ++e) {
    if (c[e] < 0) {
      c[e] = 0;
      if (static_cast<int>(e) != d && e == 1) sign = -sign;
    } else if (c[e] >= n[e]) {
      c[e] = n[e] - 1;
    }
  }
  return sign * u[static_cast<std::size_t>(d)][grid_.face_index(d, c[0], c[1], c[2])];
}

// e = −(εu·∇)u + ∇·(εν∇u) on the interior faces normal to d, both written as sums over the
// faces of the face-centred control volume: advection as Σ F (u_f − u_P) (CFDEM's
// div(φ,U) − U div(φ), with the previous step's divergence-free flux), viscosity as central
// differences with the mean ε of the two velocity points.
void VansSolver::explicit_terms(std::vector<double>& e, std::vector<double>& visc, int d, int i0,
                                int i1) const {
  const C3 n = grid_.face_dims(d);
  const auto du = static_cast<std::size_t>(d);
  const double h = grid_.h, S = grid_.face_area(), V = grid_.cell_volume();
  const double nu = settings_.viscosity / settings_.density;
  // The velocity with two layers of get()'s boundary ghosts on every side, so that the
  // stencil below (TVD reaches two faces out) reads it without a branch.
  constexpr int pad = 2;
  const C3 m{n[0] + 2 * pad, n[1] + 2 * pad, n[2] + 2 * pad};
  const std::array<long, 3> sp{1, m[0], static_cast<long>(m[0]) * m[1]};
  std::vector<double> ug(static_cast<std::size_t>(sp[2]) * m[2]);
  const std::vector<double>& ud = u[du];
  for (int k = 0; k < m[2]; ++k)
    for (int j = 0; j < m[1]; ++j) {
      const int kk = k - pad, jj = j - pad;
      const bool row_inside = kk >= 0 && kk < n[2] && jj >= 0 && jj < n[1];
      double* out = ug.data() + sp[1] * j + sp[2] * k;
      const std::size_t row = grid_.face_index(d, 0, row_inside ? jj : 0, row_inside ? kk : 0);
      for (int i = 0; i < m[0]; ++i) {
        const int ii = i - pad;
        out[i] = row_inside && ii >= 0 && ii < n[0] ? ud[row + static_cast<std::size_t>(ii)]
                                                    : get(d, ii, jj, kk);
      }
    }
  // Flat strides of the three face arrays (face_index without its per-call dims).
  std::array<std::array<long, 3>, 3> fs{};
  for (int dd = 0; dd < 3; ++dd) {
    const C3 m3 = grid_.face_dims(dd);
    fs[static_cast<std::size_t>(dd)] = {1, m3[0], static_cast<long>(m3[0]) * m3[1]};
  }
  const auto flat = [&](int dd, const C3& f) {
    const auto& st = fs[static_cast<std::size_t>(dd)];
    return f[0] + st[1] * f[1] + st[2] * f[2];
  };
  const std::vector<double>& epsd = epsf_[du];
  const long rows = static_cast<long>(n[1]) * n[2];
#pragma omp parallel for schedule(static) if (rows * (i1 - i0) > 4000)
  for (long row = 0; row < rows; ++row)
    for (int i = i0; i < i1; ++i) {
      const long q = row * n[0] + i;
      const C3 P{i, static_cast<int>(row % n[1]), static_cast<int>(row / n[1])};
      if (P[du] == 0 || P[du] == n[du] - 1) {
        e[static_cast<std::size_t>(q)] = 0;
        visc[static_cast<std::size_t>(q)] = 0;
        continue;
      }
      const long gP = (P[0] + pad) + sp[1] * (P[1] + pad) + sp[2] * (P[2] + pad);
      const auto ug_at = [&](long offset) { return ug[static_cast<std::size_t>(gP + offset)]; };
      const double uP = u[du][static_cast<std::size_t>(q)];
      const double epsP = epsd[static_cast<std::size_t>(q)];
      double adv = 0, vis = 0;
      for (int ed = 0; ed < 3; ++ed) {
        const auto eu = static_cast<std::size_t>(ed);
        const long st = sp[eu];
        const std::vector<double>& fo = flux_old_[eu];
        for (int s = -1; s <= 1; s += 2) {
          double F;  // flux through the CV face in +e: the mean of the two faces it spans
          if (ed == d) {
            const long sd = fs[du][du];
            const long lo = s > 0 ? q : q - sd;
            F = 0.5 * (fo[static_cast<std::size_t>(lo)] + fo[static_cast<std::size_t>(lo + sd)]);
          } else {
            // e-faces of the two cells beside face P: fa of the cell above, fb of the one below.
            const long fa = flat(ed, P) + (s > 0 ? fs[eu][eu] : 0);
            const long fb = fa - fs[eu][du];
            F = 0.5 * (fo[static_cast<std::size_t>(fa)] + fo[static_cast<std::size_t>(fb)]);
          }
          // The CV face lies between L and R = L + e.
          const long L = s < 0 ? -st : 0, R = L + st;
          const double uf = F >= 0 ? tvd_value(ug_at(L - st), ug_at(L), ug_at(R))
                                   : tvd_value(ug_at(R + st), ug_at(R), ug_at(L));
          adv += s * F * (uf - uP);
          const int N = P[eu] + s;
          const bool inside = N >= 0 && N < n[eu];
          const double epsN = inside ? epsd[static_cast<std::size_t>(q + s * fs[du][eu])] : epsP;
          vis += nu * 0.5 * (epsP + epsN) * S * (ug_at(s * st) - uP) / h;
        }
      }
      e[static_cast<std::size_t>(q)] = (vis - adv) / V;
      visc[static_cast<std::size_t>(q)] = vis / V;
    }
}

void VansSolver::initialize_plug_flow() {
  for (auto& a : u) std::fill(a.begin(), a.end(), 0.0);
  const C3 n = grid_.face_dims(1);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        u[1][grid_.face_index(1, i, j, k)] = settings_.inlet_velocity / face_eps(1, i, j, k);
  std::fill(p.begin(), p.end(), 0.0);
}

FlowStepInfo VansSolver::step(double dt) {
  const C3 n3 = cell_dims(grid_);
  const double h = grid_.h, S = grid_.face_area();
  const double inv_rho = 1 / settings_.density;
  // Per face: û (the velocity without the pressure term), γ = ε_f/A_f (the correction's
  // coefficient) and ε_f.
  std::array<std::vector<double>, 3> uhat, gam;
  auto& epsf = epsf_;
  // This rank's work (GasColumns): the cells of columns [c0, c1), the faces of those columns,
  // and along x the faces [c0, c1] (face c1 is the next rank's, but the assembly of column
  // c1 − 1 reads its û and γ, cheaper to compute twice than to send).
  const int c0 = cols_.begin(), c1 = cols_.end();
  const bool any = c0 < c1;
  const auto work = [&](int d) {
    return std::array<int, 2>{c0, any ? (d == 0 ? std::min(c1 + 1, n3[0] + 1) : c1) : c0};
  };
  // The previous step's fluxes ε^n_f u^n_f S (advecting) and the new face ε, two faces beyond
  // the work on either side (the explicit terms' stencil).
  for (int d = 0; d < 3; ++d) {
    const auto du = static_cast<std::size_t>(d);
    const C3 n = grid_.face_dims(d);
    flux_old_[du].resize(grid_.faces(d));
    epsf[du].resize(grid_.faces(d));
    const int lo = std::max(0, work(d)[0] - 2), hi = std::min(n[0], work(d)[1] + 2);
#pragma omp parallel for collapse(2) schedule(static) if (grid_.faces(d) > 4000)
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = lo; i < hi; ++i) {
          const std::size_t f = grid_.face_index(d, i, j, k);
          flux_old_[du][f] = face_eps_of(eps_old, d, i, j, k) * u[du][f] * grid_.face_area();
          epsf[du][f] = face_eps(d, i, j, k);
        }
  }
  for (int d = 0; d < 3; ++d) {
    const auto du = static_cast<std::size_t>(d);
    const C3 n = grid_.face_dims(d);
    std::vector<double> e(grid_.faces(d), 0.0);
    const auto w = work(d);
    explicit_terms(e, visc_[du], d, w[0], w[1]);
    uhat[du].assign(grid_.faces(d), 0.0);
    gam[du].assign(grid_.faces(d), 0.0);
#pragma omp parallel for collapse(2) schedule(static) if (grid_.faces(d) > 4000)
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = w[0]; i < w[1]; ++i) {
          const std::size_t f = grid_.face_index(d, i, j, k);
          C3 c{i, j, k};
          if (c[du] == 0 || c[du] == n3[du]) continue;  // boundary faces: below
          const std::size_t hi = grid_.index(c[0], c[1], c[2]);
          --c[du];
          const std::size_t lo = grid_.index(c[0], c[1], c[2]);
          const double eo = 0.5 * (eps_old[lo] + eps_old[hi]);
          const double kr = 0.5 * (ksl[lo] + ksl[hi]) * inv_rho;
          const Vec3 usf = 0.5 * (us[lo] + us[hi]);
          const double usd = d == 0 ? usf.x : d == 1 ? usf.y : usf.z;
          const double A = eo / dt + kr;
          uhat[du][f] = (eo * u[du][f] / dt + e[f] + kr * usd) / A;
          gam[du][f] = epsf[du][f] / A;
        }
  }
  // Outlet faces: û by zero gradient from the face below, A from the top cell.
  {
    const int j = n3[1];
    for (int k = 0; k < n3[2]; ++k)
      for (int i = c0; i < c1; ++i) {
        const std::size_t f = grid_.face_index(1, i, j, k);
        const std::size_t below = grid_.face_index(1, i, j - 1, k);
        const std::size_t c = grid_.index(i, j - 1, k);
        const double A = eps_old[c] / dt + ksl[c] * inv_rho;
        uhat[1][f] = uhat[1][below];
        gam[1][f] = epsf[1][f] / A;
      }
  }
  // Assemble Σ a (p_P − p_N) = −Σ S ε_f û_out (+ S U at the inlet).
  Pressure& ps = *pressure_;
  double* val = ps.a.valuePtr();
  const long cell_rows = static_cast<long>(n3[1]) * n3[2];
#pragma omp parallel for schedule(static) if (cell_rows * (c1 - c0) > 4000)
  for (long row = 0; row < cell_rows; ++row)
    for (int ci = c0; ci < c1; ++ci) {
      const long r = row * n3[0] + ci;
      const C3 c{ci, static_cast<int>(row % n3[1]), static_cast<int>(row / n3[1])};
      const auto& sl = ps.slot[static_cast<std::size_t>(r)];
      double diag = 0, rhs = 0;
      for (int d = 0; d < 3; ++d) {
        const auto du = static_cast<std::size_t>(d);
        for (int s = -1; s <= 1; s += 2) {
          C3 f = c;
          if (s > 0) ++f[du];
          const std::size_t fi = grid_.face_index(d, f[0], f[1], f[2]);
          const bool boundary = f[du] == 0 || f[du] == n3[du];
          const int q = sl[static_cast<std::size_t>(s < 0 ? 1 + 2 * d : 2 + 2 * d)];
          if (!boundary) {
            const double a = S * epsf[du][fi] * gam[du][fi] / h;
            diag += a;
            val[q] = -a;
            rhs -= s * S * epsf[du][fi] * uhat[du][fi];
          } else if (d == 1 && s > 0) {  // outlet, p = 0 at h/2
            diag += 2 * S * epsf[du][fi] * gam[du][fi] / h;
            rhs -= S * epsf[du][fi] * uhat[du][fi];
          } else if (d == 1 && s < 0) {  // inlet, ε = 1
            rhs += S * settings_.inlet_velocity;
          }
        }
      }
      val[sl[0]] = diag;
      ps.b[r] = rhs;
    }
  for (std::size_t r = 0; r < grid_.cells(); ++r) ps.x[static_cast<long>(r)] = p[r];
  FlowStepInfo info = ps.multigrid
                          ? ps.solve_mg(cols_, settings_.tolerance, settings_.max_iterations)
                          : ps.solve_ic();
  cols_.for_own([&](long first, long last) {
    for (long r = first; r < last; ++r) p[static_cast<std::size_t>(r)] = ps.x[r];
  });
  cols_.halo(p.data());  // the correction of face c0 reads column c0 − 1
  // Correct: u = û − (ε_f/A_f) ∇p on every face that is not fixed (this rank's faces).
  for (int d = 0; d < 3; ++d) {
    const auto du = static_cast<std::size_t>(d);
    const C3 n = grid_.face_dims(d);
    const int hi = any ? (d == 0 ? cols_.face_end() : c1) : c0;
#pragma omp parallel for collapse(2) schedule(static) if (grid_.faces(d) > 4000)
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = c0; i < hi; ++i) {
          C3 c{i, j, k};
          const std::size_t f = grid_.face_index(d, i, j, k);
          if (c[du] == 0) {
            u[du][f] = d == 1 ? settings_.inlet_velocity : 0.0;
            continue;
          }
          if (c[du] == n3[du]) {
            if (d == 1) {
              --c[du];
              u[du][f] = uhat[du][f] + gam[du][f] * p[grid_.index(c[0], c[1], c[2])] / (0.5 * h);
            } else {
              u[du][f] = 0.0;
            }
            continue;
          }
          const double ph = p[grid_.index(c[0], c[1], c[2])];
          --c[du];
          const double pl = p[grid_.index(c[0], c[1], c[2])];
          u[du][f] = uhat[du][f] - gam[du][f] * (ph - pl) / h;
        }
  }
  // Every rank's faces and cells to every rank: the particles anywhere read them.
  for (int d = 0; d < 3; ++d) {
    const auto du = static_cast<std::size_t>(d);
    const int row = grid_.face_dims(d)[0];
    cols_.share(u[du], row, d == 0);
    cols_.share(visc_[du], row, d == 0);
  }
  cols_.share(p, n3[0], false);
  info.continuity = cols_.comm().max(continuity_residual(dt, c0, c1));
  return info;
}

double VansSolver::face_flux(int d, std::size_t f) const {
  const C3 n = grid_.face_dims(d);
  const int i = static_cast<int>(f % static_cast<std::size_t>(n[0]));
  const int j =
      static_cast<int>((f / static_cast<std::size_t>(n[0])) % static_cast<std::size_t>(n[1]));
  const int k =
      static_cast<int>(f / (static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1])));
  return face_eps(d, i, j, k) * u[static_cast<std::size_t>(d)][f] * grid_.face_area();
}

double VansSolver::continuity_residual(double dt, int i0, int i1) const {
  if (i1 < 0) i1 = grid_.nx;
  double worst = 0;
#pragma omp parallel for collapse(2) schedule(static) reduction(max \
                                                                : worst) if (grid_.cells() > 4000)
  for (int k = 0; k < grid_.nz; ++k)
    for (int j = 0; j < grid_.ny; ++j)
      for (int i = i0; i < i1; ++i) {
        const double net = face_flux(0, grid_.face_index(0, i + 1, j, k)) -
                           face_flux(0, grid_.face_index(0, i, j, k)) +
                           face_flux(1, grid_.face_index(1, i, j + 1, k)) -
                           face_flux(1, grid_.face_index(1, i, j, k)) +
                           face_flux(2, grid_.face_index(2, i, j, k + 1)) -
                           face_flux(2, grid_.face_index(2, i, j, k));
        worst = std::max(worst, std::abs(net) * dt / grid_.cell_volume());
      }
  return worst;
}

Vec3 VansSolver::cell_velocity(std::size_t c) const {
  const int i = static_cast<int>(c % static_cast<std::size_t>(grid_.nx));
  const int j = static_cast<int>((c / static_cast<std::size_t>(grid_.nx)) %
                                 static_cast<std::size_t>(grid_.ny));
  const int k = static_cast<int>(
      c / (static_cast<std::size_t>(grid_.nx) * static_cast<std::size_t>(grid_.ny)));
  return {0.5 * (u[0][grid_.face_index(0, i, j, k)] + u[0][grid_.face_index(0, i + 1, j, k)]),
          0.5 * (u[1][grid_.face_index(1, i, j, k)] + u[1][grid_.face_index(1, i, j + 1, k)]),
          0.5 * (u[2][grid_.face_index(2, i, j, k)] + u[2][grid_.face_index(2, i, j, k + 1)])};
}

// Central difference where both neighbours exist (Gauss-linear on a uniform grid), one-sided
// at the walls and the inlet, and towards p = 0 at h/2 under the outlet.
Vec3 VansSolver::pressure_gradient(std::size_t c) const {
  const C3 n3 = cell_dims(grid_);
  const C3 ci{
      static_cast<int>(c % static_cast<std::size_t>(n3[0])),
      static_cast<int>((c / static_cast<std::size_t>(n3[0])) % static_cast<std::size_t>(n3[1])),
      static_cast<int>(c / (static_cast<std::size_t>(n3[0]) * static_cast<std::size_t>(n3[1])))};
  std::array<double, 3> g{};
  for (std::size_t d = 0; d < 3; ++d) {
    double sum = 0;
    int count = 0;
    if (ci[d] > 0) {
      C3 m = ci;
      --m[d];
      sum += (p[c] - p[grid_.index(m[0], m[1], m[2])]) / grid_.h;
      ++count;
    }
    if (ci[d] < n3[d] - 1) {
      C3 m = ci;
      ++m[d];
      sum += (p[grid_.index(m[0], m[1], m[2])] - p[c]) / grid_.h;
      ++count;
    } else if (d == 1) {
      sum += (0 - p[c]) / (0.5 * grid_.h);
      ++count;
    }
    g[d] = count ? sum / count : 0.0;
  }
  return {g[0], g[1], g[2]};
}

Vec3 VansSolver::viscous_term(std::size_t c) const {
  const int i = static_cast<int>(c % static_cast<std::size_t>(grid_.nx));
  const int j = static_cast<int>((c / static_cast<std::size_t>(grid_.nx)) %
                                 static_cast<std::size_t>(grid_.ny));
  const int k = static_cast<int>(
      c / (static_cast<std::size_t>(grid_.nx) * static_cast<std::size_t>(grid_.ny)));
  return {
      0.5 * (visc_[0][grid_.face_index(0, i, j, k)] + visc_[0][grid_.face_index(0, i + 1, j, k)]),
      0.5 * (visc_[1][grid_.face_index(1, i, j, k)] + visc_[1][grid_.face_index(1, i, j + 1, k)]),
      0.5 * (visc_[2][grid_.face_index(2, i, j, k)] + visc_[2][grid_.face_index(2, i, j, k + 1)])};
}

}  // namespace gd::sim
