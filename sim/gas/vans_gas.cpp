#include "sim/gas/vans_gas.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "sim/gas/drag_factory.hpp"
#include "sim/parallel/fixed_sum.hpp"

namespace gd::sim {

namespace {

GasGrid checked_grid(const GasSettings& gs, const Box& box) {
  const GasGrid g = grid_covering(box.width, box.height, box.thickness, gs.cell_size);
  if (g.nx == 0 || g.ny == 0 || g.nz == 0)
    throw Error("gas.cell_size", "the box is not a whole number of " +
                                     std::to_string(gs.cell_size) + " m cells in every direction");
  if (g.ny < 2) throw Error("gas.cell_size", "the grid needs at least 2 cells in height");
  return g;
}

FlowSettings flow_settings(const GasSettings& gs) {
  FlowSettings f;
  f.density = gs.density;
  f.viscosity = gs.viscosity;
  f.inlet_velocity = gs.U;
  f.tolerance = gs.tolerance;
  f.max_iterations = gs.max_iterations;
  f.preconditioner = gs.preconditioner;
  return f;
}

}  // namespace

VansGas::VansGas(const GasSettings& gs, const Box& box, double dem_dt)
    : gs_(gs),
      solver_(checked_grid(gs, box), flow_settings(gs)),
      drag_(make_drag_law(gs.drag)),
      vf_(make_void_fraction(gs.void_fraction)) {
  const double steps = gs.dt / dem_dt;
  const long per_cfd = std::lround(steps);
  if (per_cfd < 1 || std::abs(steps - static_cast<double>(per_cfd)) > 1e-6 * steps)
    throw Error("gas.dt", "the CFD step must be a whole number of DEM steps (run.dt)");
  interval_ = gs.coupling_interval > 0 ? gs.coupling_interval : static_cast<int>(per_cfd);
  if (interval_ % per_cfd != 0)
    throw Error("gas.coupling_interval",
                "must be a whole number of CFD steps (" + std::to_string(per_cfd) + " DEM steps)");
  substeps_ = static_cast<int>(interval_ / per_cfd);
  cfd_dt_ = static_cast<double>(per_cfd) * dem_dt;
  const std::size_t n = solver_.grid().cells();
  eps_prev_.assign(n, 1.0);
  eps_next_.assign(n, 1.0);
  ksl_prev_.assign(n, 0.0);
  ksl_next_.assign(n, 0.0);
  us_prev_.assign(n, Vec3{});
  us_next_.assign(n, Vec3{});
}

void VansGas::set_inlet_velocity(double U) {
  gs_.U = U;
  solver_.set_inlet_velocity(U);
}

void VansGas::blend(const std::vector<double>& prev, const std::vector<double>& next, double tau,
                    std::vector<double>& out) {
  out.resize(next.size());
  for (std::size_t c = 0; c < next.size(); ++c) out[c] = (1 - tau) * prev[c] + tau * next[c];
}

void VansGas::blend(const std::vector<Vec3>& prev, const std::vector<Vec3>& next, double tau,
                    std::vector<Vec3>& out) {
  out.resize(next.size());
  for (std::size_t c = 0; c < next.size(); ++c) out[c] = (1 - tau) * prev[c] + tau * next[c];
}

void VansGas::couple(System& s, const CouplingContext& ctx) {
  const GasGrid& g = solver_.grid();
  const std::size_t ncell = g.cells(), np = s.size();
  const int nt = ctx.threads;
  const bool first = couplings_ == 0;
  // 1. Cell fields from the particles at x(t): ε, Us (CFDEM's dense averaging, volume
  // weighted). The previous coupling's become the start of the blend.
  eps_prev_.swap(eps_next_);
  us_prev_.swap(us_next_);
  ksl_prev_.swap(ksl_next_);
  const Communicator& comm = ctx.comm;
  if (comm.parallel() && gs_.preconditioner != "multigrid")
    throw Error("gas.preconditioner", "\"" + gs_.preconditioner +
                                          "\" runs on one rank only: a run on several ranks "
                                          "needs \"multigrid\"");
  solver_.distribute(comm);
  vf_->weights(s, g, pc_, nt);
  // The particle→cell sums over the owned particles and the ranks, in fixed point (the same
  // bits for any order, thread and rank count): solid volumes, which give ε, to 2^-60 V_c,
  // volume × velocity to 2^-62 · 4 V_c · 1000 m/s.
  const double vc = g.cell_volume();
  FixedSum wsum_fx(ncell, 4 * vc, "void fraction"), us_fx(3 * ncell, 4e3 * vc, "gas: Us");
  const auto stride = static_cast<std::size_t>(pc_.stride);
  const long n = static_cast<long>(np);
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    FixedSum::Partial wpart = wsum_fx.partial(), upart = us_fx.partial();
#pragma omp for schedule(static) nowait
    for (long li = 0; li < n; ++li) {
      const auto i = static_cast<std::size_t>(li);
      if (s.ghost(i)) continue;
      const double vp = particle_volume(s.radius[i]);
      for (std::size_t q = 0; q < pc_.count[i]; ++q) {
        const std::size_t c = pc_.cell[i * stride + q];
        const double w = pc_.weight[i * stride + q] * vp;
        wpart.add(c, w);
        upart.add(3 * c, w * s.v[i].x);
        upart.add(3 * c + 1, w * s.v[i].y);
        upart.add(3 * c + 2, w * s.v[i].z);
      }
    }
#pragma omp critical(vans_gas_fixed_sum)
    {
      wsum_fx.merge(wpart);
      us_fx.merge(upart);
    }
  }
  const std::vector<double> wsum = wsum_fx.total(comm), usum = us_fx.total(comm);
  const VoidFractionResult vr = void_fraction_from_solid(wsum, g, gs_.alpha_min, eps_next_);
  us_next_.assign(ncell, Vec3{});
  for (std::size_t c = 0; c < ncell; ++c)
    if (wsum[c] > 0)
      us_next_[c] = (1 / wsum[c]) * Vec3{usum[3 * c], usum[3 * c + 1], usum[3 * c + 2]};
  if (first) {
    // No volume source from particles that "appear" at t = 0 (CFDEM's start-up rule).
    eps_prev_ = eps_next_;
    us_prev_ = us_next_;
    solver_.eps = eps_next_;
    solver_.eps_old = eps_next_;
    solver_.initialize_plug_flow();
  }
  // 2. Particle forces from the new ε and the current flow (a one-step lag, as CFDEM).
  std::vector<Vec3> ucell(ncell), gradp(ncell), visc(ncell);
  for (std::size_t c = 0; c < ncell; ++c) {
    ucell[c] = solver_.cell_velocity(c);
    gradp[c] = solver_.pressure_gradient(c);
    visc[c] = solver_.viscous_term(c);
  }
  const double rho = gs_.density;
  const double eps_lo = std::min(gs_.eps_clamp, 1.0);
  // 3. (in the same pass) Ksl as CFDEM's implicitCouple: |Σ_p w_pc F_p| / |U_c − Us_c| / V_c
  // (the force sums in fixed point to 2^-62 · 16 N).
  FixedSum f_fx(3 * ncell, 16.0, "gas: drag sum");
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    FixedSum::Partial fpart = f_fx.partial();
#pragma omp for schedule(static) nowait
    for (long li = 0; li < n; ++li) {
      const auto i = static_cast<std::size_t>(li);
      if (s.ghost(i)) continue;  // its owner freezes its terms
      const std::size_t c = g.cell_index(s.x[i]);
      const double vp = particle_volume(s.radius[i]);
      const double e = std::clamp(eps_next_[c], eps_lo, 1.0);
      const Vec3 uf = ucell[c];
      const double beta = drag_->beta({e, 2 * s.radius[i], norm(uf - s.v[i]), rho, gs_.viscosity});
      const double k = vp * beta;
      s.drag_coefficient[i] = k;
      s.fluid_velocity[i] = uf;
      // Model A: −V_p ∇p and V_p ∇·τ on the particles only (p kinematic, hence ρ).
      s.explicit_force[i] = (vp * rho) * (visc[c] - gradp[c]);
      const Vec3 f = k * (uf - s.v[i]);
      for (std::size_t q = 0; q < pc_.count[i]; ++q) {
        const std::size_t cq = pc_.cell[i * stride + q];
        const Vec3 wf = pc_.weight[i * stride + q] * f;
        fpart.add(3 * cq, wf.x);
        fpart.add(3 * cq + 1, wf.y);
        fpart.add(3 * cq + 2, wf.z);
      }
    }
#pragma omp critical(vans_gas_fixed_sum)
    f_fx.merge(fpart);
  }
  const std::vector<double> fs = f_fx.total(comm);
  std::vector<Vec3> fsum(ncell);
  for (std::size_t c = 0; c < ncell; ++c) fsum[c] = {fs[3 * c], fs[3 * c + 1], fs[3 * c + 2]};
  ksl_next_.assign(ncell, 0.0);
  if (gs_.two_way)
    for (std::size_t c = 0; c < ncell; ++c) {
      const double slip = norm(ucell[c] - us_next_[c]);
      if (slip <= 1e-15 || eps_next_[c] >= 1 - 1e-15) continue;
      ksl_next_[c] = std::min(norm(fsum[c]) / slip / g.cell_volume(), 1e10);
    }
  if (first) ksl_prev_ = ksl_next_;
  // 4. The gas from the previous coupling to t, ε, Us and Ksl blended as CFDEM does; at the
  // paper's 1:1 ratio of CFD step to coupling interval τ = 1 and the blend is the new field.
  if (!first) {
    for (int k = 1; k <= substeps_; ++k) {
      const double tau = static_cast<double>(k) / substeps_;
      solver_.eps_old = solver_.eps;
      blend(eps_prev_, eps_next_, tau, solver_.eps);
      blend(us_prev_, us_next_, tau, solver_.us);
      blend(ksl_prev_, ksl_next_, tau, solver_.ksl);
      const FlowStepInfo info = solver_.step(cfd_dt_);
      status_.iterations = info.iterations;
      status_.continuity = info.continuity;
    }
  }
  status_.lost_volume = vr.lost_volume;
  double se = 0;
  long ne = 0;
  for (std::size_t c = 0; c < ncell; ++c)
    if (wsum[c] > 0) {
      se += eps_next_[c];
      ++ne;
    }
  status_.mean_eps = ne ? se / static_cast<double>(ne) : 1.0;
  ++couplings_;
}

void VansGas::apply(System& s, int threads) const {
  if (couplings_ == 0) return;  // not coupled yet
  // Ghosts too (what their owner froze at the last rebuild): their forces are discarded, and a
  // loop without a branch is the cheaper one.
  const long n = static_cast<long>(s.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long li = 0; li < n; ++li) {
    const auto i = static_cast<std::size_t>(li);
    const Vec3 f = s.explicit_force[i] + s.drag_coefficient[i] * (s.fluid_velocity[i] - s.v[i]);
    s.f_fluid[i] = f;
    s.f[i] = s.f[i] + f;
  }
}

namespace {

std::vector<Vec3> unflat(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

void write3(H5Writer& w, const std::string& name, const std::vector<Vec3>& v,
            const std::string& units) {
  const auto f = flat(v);
  w.write<double>(name, f, {v.size(), 3}, units);
}

}  // namespace

// Everything the next step reads, in full precision, so a resumed run is bit-identical.
void VansGas::save(H5Writer& w, const std::string& group, const System& by_id) const {
  const std::string g = group + "/";
  for (int d = 0; d < 3; ++d) {
    const std::string c = std::to_string(d);
    w.write(g + "u" + c, solver_.u[static_cast<std::size_t>(d)], "m/s");
    w.write(g + "viscous" + c, solver_.viscous_faces()[static_cast<std::size_t>(d)], "m/s^2");
  }
  w.write(g + "p", solver_.p, "m^2/s^2");
  w.write(g + "eps", solver_.eps, "1");
  w.write(g + "eps_old", solver_.eps_old, "1");
  w.write(g + "ksl", solver_.ksl, "kg/m^3/s");
  write3(w, g + "us", solver_.us, "m/s");
  w.write(g + "eps_prev", eps_prev_, "1");
  w.write(g + "eps_next", eps_next_, "1");
  w.write(g + "ksl_prev", ksl_prev_, "kg/m^3/s");
  w.write(g + "ksl_next", ksl_next_, "kg/m^3/s");
  write3(w, g + "us_prev", us_prev_, "m/s");
  write3(w, g + "us_next", us_next_, "m/s");
  w.write(g + "drag_coefficient", by_id.drag_coefficient, "kg/s");
  write3(w, g + "fluid_velocity", by_id.fluid_velocity, "m/s");
  write3(w, g + "explicit_force", by_id.explicit_force, "N");
  const std::vector<double> state{static_cast<double>(couplings_),
                                  gs_.U,
                                  static_cast<double>(status_.iterations),
                                  status_.continuity,
                                  status_.lost_volume,
                                  status_.mean_eps};
  w.write(g + "state", state, "1");
}

void VansGas::load(const H5Reader& r, const std::string& group, System& by_id) {
  const std::string g = group + "/";
  const auto need = [&](const std::string& name, std::size_t size) {
    auto v = r.read<double>(g + name);
    if (v.size() != size)
      throw Error(g + name, "checkpoint gas field has " + std::to_string(v.size()) +
                                " values, the scenario's grid needs " + std::to_string(size));
    return v;
  };
  const GasGrid& gr = solver_.grid();
  const std::size_t n = gr.cells();
  for (int d = 0; d < 3; ++d) {
    const std::string c = std::to_string(d);
    solver_.u[static_cast<std::size_t>(d)] = need("u" + c, gr.faces(d));
    solver_.viscous_faces()[static_cast<std::size_t>(d)] = need("viscous" + c, gr.faces(d));
  }
  solver_.p = need("p", n);
  solver_.eps = need("eps", n);
  solver_.eps_old = need("eps_old", n);
  solver_.ksl = need("ksl", n);
  solver_.us = unflat(need("us", 3 * n));
  eps_prev_ = need("eps_prev", n);
  eps_next_ = need("eps_next", n);
  ksl_prev_ = need("ksl_prev", n);
  ksl_next_ = need("ksl_next", n);
  us_prev_ = unflat(need("us_prev", 3 * n));
  us_next_ = unflat(need("us_next", 3 * n));
  if (by_id.size() > 0) {
    const std::size_t np = by_id.size();
    by_id.drag_coefficient = need("drag_coefficient", np);
    by_id.fluid_velocity = unflat(need("fluid_velocity", 3 * np));
    by_id.explicit_force = unflat(need("explicit_force", 3 * np));
  }
  const auto st = need("state", 6);
  couplings_ = static_cast<long>(st[0]);
  set_inlet_velocity(st[1]);
  status_.iterations = static_cast<int>(st[2]);
  status_.continuity = st[3];
  status_.lost_volume = st[4];
  status_.mean_eps = st[5];
}

// Per snapshot: the cell fields as (nz, ny, nx[, 3]) arrays in the grid's index order (x
// fastest), and each particle's drag, `s` being the particles in id order.
void VansGas::write_snapshot(H5Writer& w, const std::string& group, const System& s,
                             bool double_precision) const {
  const GasGrid& g = solver_.grid();
  const std::size_t n = g.cells();
  const H5Dims cells{static_cast<unsigned long long>(g.nz), static_cast<unsigned long long>(g.ny),
                     static_cast<unsigned long long>(g.nx)};
  H5Dims cells3 = cells;
  cells3.push_back(3);
  std::vector<double> sup(3 * n), pa(n);
  for (std::size_t c = 0; c < n; ++c) {
    const Vec3 u = solver_.eps[c] * solver_.cell_velocity(c);
    sup[3 * c] = u.x;
    sup[3 * c + 1] = u.y;
    sup[3 * c + 2] = u.z;
    pa[c] = gs_.density * solver_.p[c];
  }
  std::vector<double> drag(3 * s.size(), 0.0);
  if (couplings_ > 0)
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 f = s.drag_coefficient[i] * (s.fluid_velocity[i] - s.v[i]);
      drag[3 * i] = f.x;
      drag[3 * i + 1] = f.y;
      drag[3 * i + 2] = f.z;
    }
  const auto put = [&](const std::string& name, const std::vector<double>& v, const H5Dims& dims,
                       const std::string& units) {
    if (double_precision) {
      w.write<double>(name, v, dims, units);
    } else {
      std::vector<float> f(v.begin(), v.end());
      w.write<float>(name, f, dims, units);
    }
  };
  put(group + "/eps", solver_.eps, cells, "1");
  put(group + "/superficial_velocity", sup, cells3, "m/s");
  put(group + "/p", pa, cells, "Pa");
  put(group + "/drag", drag, {s.size(), 3}, "N");
}

}  // namespace gd::sim
