#include "sim/dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>

#include "sim/dem/cell_verlet_search.hpp"
#include "sim/dem/hertz_mindlin.hpp"
#include "sim/dem/integrator.hpp"
#include "sim/gas/no_gas.hpp"

namespace gd::sim {

namespace {

// Runs f and adds its wall-clock time to acc (the benchmark's breakdown).
template <class F>
void timed(double& acc, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  acc += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// F_i += m_i g_eff + F_fp,i: the body and fluid terms of eq. (1).
void add_body_forces(System& s, Vec3 g, int threads) {
  const auto n = static_cast<long>(s.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long i = 0; i < n; ++i) s.f[i] = (s.f[i] + s.mass[i] * g) + s.f_fluid[i];
}

}  // namespace

Simulation::Simulation(System s, Materials materials, WallSet walls, DemSettings settings,
                       std::unique_ptr<GasCoupling> gas, ContactHistory history)
    : sys_(std::move(s)),
      materials_(std::move(materials)),
      walls_(std::move(walls)),
      settings_(settings),
      search_(std::make_unique<CellVerletSearch>(settings.skin)),
      contacts_(std::make_unique<HertzMindlinHistory>(settings.history_reset ==
                                                      HistoryReset::Separation)),
      gas_(gas ? std::move(gas) : std::make_unique<NoGas>()),
      pending_history_(std::move(history)) {}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

Vec3 Simulation::effective_gravity(double t) const {
  return settings_.vibration.effective_gravity(settings_.gravity, t);
}

CouplingContext Simulation::coupling_context(double interval) const {
  CouplingContext c;
  c.time = time();
  c.interval = interval;
  c.dem_dt = settings_.dt;
  c.box = settings_.box;
  c.g_eff = effective_gravity(time());
  c.vibration = settings_.vibration;
  c.threads = threads();
  return c;
}

int Simulation::threads() const {
  const long per = std::max(1L, settings_.min_particles_per_thread);
  const long want = static_cast<long>(sys_.size()) / per;
  return static_cast<int>(std::clamp(want, 1L, static_cast<long>(omp_get_max_threads())));
}

void Simulation::rebuild() {
  // "rebuild": separated pairs kept their history until now; it goes here, as in LIGGGHTS.
  if (settings_.history_reset == HistoryReset::Rebuild && nl_.built_for(sys_))
    nl_.forget_separated();
  ContactHistory h = nl_.built_for(sys_) ? nl_.export_history(sys_) : std::move(pending_history_);
  search_->build(sys_, walls_, h, nl_, threads());
  pending_history_ = {};
}

// F_i = F_c,i + F_fp,i + m_i g_eff(t): the right-hand side of eq. (1).
void Simulation::forces(double history_dt, ContactStats* stats) {
  const int nthreads = threads();
  timed(times_.contacts,
        [&] { contacts_->compute(sys_, nl_, walls_, materials_, history_dt, stats, nthreads); });
  timed(times_.gas, [&] { gas_->apply(sys_, nthreads); });
  timed(times_.body, [&] { add_body_forces(sys_, effective_gravity(time()), nthreads); });
}

void Simulation::setup(ContactStats* stats) {
  rebuild();
  gas_->couple(sys_, coupling_context(0.0));
  // The force call projects and caps ξ as in any step; LIGGGHTS' setup writes no history
  // back, so the stored ξ are put back as they were.
  std::vector<Vec3> pairs = nl_.history, walls = nl_.wall_history;
  forces(0.0, stats);
  nl_.history = std::move(pairs);
  nl_.wall_history = std::move(walls);
  ready_ = true;
}

// One step of eq. (1) by velocity Verlet.
void Simulation::step(ContactStats* stats) {
  if (!ready_) setup();
  const double dt = settings_.dt;
  const int nthreads = threads();
  // Half kick with F(t), drift to x(t + dt),
  timed(times_.integrate, [&] { VelocityVerlet::initial(sys_, dt, nthreads); });
  ++step_;
  // the neighbours of the new positions,
  timed(times_.neighbors, [&] {
    if (search_->needs_rebuild(sys_, nl_, nthreads)) rebuild();
  });
  // the gas's F_fp every coupling interval,
  if (step_ % gas_->interval() == 0)
    timed(times_.gas,
          [&] { gas_->couple(sys_, coupling_context(gas_->interval() * settings_.dt)); });
  // F(t + dt),
  forces(dt, stats);
  // and the second half kick.
  timed(times_.integrate, [&] { VelocityVerlet::final(sys_, dt, nthreads); });
}

void Simulation::run(long steps) {
  for (long k = 0; k < steps; ++k) step();
}

void Simulation::restore(System s, NeighborList nl, long step) {
  sys_ = std::move(s);
  nl_ = std::move(nl);
  nl_.build_transposed(sys_.size());
  nl_.mark_touching(sys_);
  step_ = step;
  pending_history_ = {};
  ready_ = true;
}

void Simulation::reset_particles(System s, ContactHistory history) {
  sys_ = std::move(s);
  nl_ = {};
  pending_history_ = std::move(history);
  ready_ = false;
}

std::size_t Simulation::bytes() const {
  const auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = cap(sys_.x) + cap(sys_.v) + cap(sys_.omega) + cap(sys_.f) + cap(sys_.torque) +
                  cap(sys_.f_fluid) + cap(sys_.radius) + cap(sys_.mass) + cap(sys_.inv_mass) +
                  cap(sys_.inv_inertia) + cap(sys_.type) + cap(sys_.id);
  b += nl_.bytes();
  if (const auto* hm = dynamic_cast<const HertzMindlinHistory*>(contacts_.get())) b += hm->bytes();
  return b;
}

}  // namespace gd::sim
