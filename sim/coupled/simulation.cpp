#include "sim/coupled/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>

#include "sim/dem/decomposition.hpp"
#include "sim/dem/dem_factory.hpp"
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

// F_i += m_i g_eff: the body term of eq. (1) (the gas adds F_fp,i after it).
void add_body_forces(System& s, Vec3 g, int threads) {
  const auto n = static_cast<long>(s.size());
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long i = 0; i < n; ++i) s.f[i] = s.f[i] + s.mass[i] * g;
}

}  // namespace

Simulation::Simulation(System s, Materials materials, WallSet walls, DemSettings settings,
                       std::unique_ptr<GasCoupling> gas, ContactHistory history)
    : sys_(std::move(s)),
      materials_(std::move(materials)),
      walls_(std::move(walls)),
      settings_(settings),
      search_(make_neighbor_search(settings)),
      contacts_(make_contact_model(settings)),
      gas_(gas ? std::move(gas) : std::make_unique<NoGas>()),
      pending_history_(std::move(history)) {
  fit_fluid_terms();
}

// A run without gas holds no fluid terms (80 B per particle); the gathered state still carries
// them, as zeros, so its files are the same either way.
void Simulation::fit_fluid_terms() {
  if (gas_->name() == "none")
    sys_.drop_fluid_terms();
  else
    sys_.hold_fluid_terms();
}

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
  c.comm = comm_;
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
  if (decomp_) {
    double r_max = 0;
    for (double r : sys_.radius) r_max = std::max(r_max, r);
    decomp_->redistribute(sys_, h, comm_.max(r_max), settings_.skin);
  }
  search_->build(sys_, walls_, h, nl_, threads());
  if (decomp_) decomp_->index_ghosts(sys_);
  pending_history_ = {};
}

void Simulation::set_communicator(Communicator comm) {
  comm_ = comm;
  search_ = make_neighbor_search(settings_, comm);
  decomp_ = comm.parallel() ? std::make_unique<Decomposition>(comm, settings_.box) : nullptr;
  nl_ = {};
  ready_ = false;
}

std::size_t Simulation::owned_size() const {
  return sys_.size() - ghost_size();
}

std::array<int, 2> Simulation::decomposition_grid() const {
  return decomp_ ? std::array<int, 2>{decomp_->columns(), decomp_->rows()}
                 : std::array<int, 2>{1, 1};
}

std::size_t Simulation::ghost_size() const {
  std::size_t g = 0;
  for (auto r : sys_.ghost_rank) g += r >= 0;
  return g;
}

long Simulation::migrations() const {
  return static_cast<long>(comm_.sum(static_cast<std::int64_t>(decomp_ ? decomp_->migrated() : 0)));
}

std::size_t Simulation::global_size() const {
  return static_cast<std::size_t>(comm_.sum(static_cast<std::int64_t>(owned_size())));
}

// F_i = F_c,i + F_fp,i + m_i g_eff(t): the right-hand side of eq. (1).
void Simulation::forces(double history_dt, ContactStats* stats) {
  const int nthreads = threads();
  timed(times_.contacts,
        [&] { contacts_->compute(sys_, nl_, walls_, materials_, history_dt, stats, nthreads); });
  timed(times_.body, [&] { add_body_forces(sys_, effective_gravity(time()), nthreads); });
  timed(times_.gas, [&] { gas_->apply(sys_, nthreads); });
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
  // (ghosts: their owners' new x, v, ω; what the drift made of them here is overwritten)
  if (decomp_) timed(times_.neighbors, [&] { decomp_->refresh(sys_); });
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

void Simulation::restore(System s, const std::vector<Vec3>& x_ref_by_id, ContactHistory history,
                         long step, long builds) {
  // Rank 0 holds every particle; the rebuild hands them out.
  std::vector<Vec3> x_now(comm_.root() ? s.size() : 0);
  for (std::size_t i = 0; i < x_now.size(); ++i) {
    x_now[static_cast<std::size_t>(s.id[i])] = s.x[i];
    s.x[i] = x_ref_by_id[static_cast<std::size_t>(s.id[i])];
  }
  sys_ = comm_.root() ? std::move(s) : System{};
  fit_fluid_terms();
  nl_ = {};
  pending_history_ = comm_.root() ? std::move(history) : ContactHistory{};
  rebuild();
  nl_.builds = builds;
  comm_.broadcast(x_now);
  for (std::size_t i = 0; i < sys_.size(); ++i)
    sys_.x[i] = x_now[static_cast<std::size_t>(sys_.id[i])];
  nl_.mark_touching(sys_);
  step_ = step;
  ready_ = true;
}

void Simulation::reset_particles(System s, ContactHistory history) {
  sys_ = std::move(s);
  fit_fluid_terms();
  nl_ = {};
  pending_history_ = std::move(history);
  ready_ = false;
}

namespace {

struct ContactEntry {
  std::int32_t a, b;
  double fn;
};

struct OwnedState {
  System::Particle p;
  Vec3 x_ref;
  std::int32_t coordination;
  double fn_sum;
};

}  // namespace

GatheredState Simulation::gather(const ContactStats* stats) const {
  const bool with_ref = nl_.x_ref.size() == sys_.size();
  std::vector<OwnedState> mine;
  // One rank: the particles go straight into the id-ordered copy (no intermediate list of
  // every particle's state), so a snapshot holds one extra copy of the particles, not three.
  GatheredState direct;
  if (!comm_.parallel()) {
    std::vector<std::int32_t> order;
    order.reserve(owned_size());
    for (std::size_t i = 0; i < sys_.size(); ++i)
      if (!sys_.ghost(i)) order.push_back(static_cast<std::int32_t>(i));
    std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
      return sys_.id[static_cast<std::size_t>(a)] < sys_.id[static_cast<std::size_t>(b)];
    });
    direct.system.reserve(order.size());
    for (const std::int32_t k : order) {
      const auto i = static_cast<std::size_t>(k);
      direct.system.push(sys_.particle(i));
      direct.x_ref.push_back(with_ref ? nl_.x_ref[i] : sys_.x[i]);
      direct.coordination.push_back(stats ? stats->coordination[i] : 0);
      direct.fn_sum.push_back(stats ? stats->fn_sum[i] : 0.0);
    }
    direct.system.ghost_rank.clear();
  } else {
    mine.reserve(owned_size());
    for (std::size_t i = 0; i < sys_.size(); ++i)
      if (!sys_.ghost(i))
        mine.push_back({sys_.particle(i), with_ref ? nl_.x_ref[i] : sys_.x[i],
                        stats ? stats->coordination[i] : 0, stats ? stats->fn_sum[i] : 0.0});
  }
  // Each pair once: on the rank that owns its owner-side particle.
  std::vector<HistoryRecord> pairs, walls;
  std::vector<ContactEntry> contacts;
  const bool built = nl_.built_for(sys_);
  const Vec3 zero{};
  for (std::size_t i = 0; built && i < sys_.size(); ++i) {
    if (sys_.ghost(i)) continue;
    for (auto k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const std::int32_t b = sys_.id[static_cast<std::size_t>(nl_.partner[uk])];
      if (nl_.history[uk] != zero) pairs.push_back({sys_.id[i], b, nl_.history[uk]});
      if (stats && uk < stats->pair_touch.size() && stats->pair_touch[uk])
        contacts.push_back({sys_.id[i], b, stats->pair_fn[uk]});
    }
    for (auto k = nl_.wall_offset[i]; k < nl_.wall_offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (nl_.wall_history[uk] != zero)
        walls.push_back({sys_.id[i], nl_.wall_index[uk], nl_.wall_history[uk]});
      const auto& w = walls_[static_cast<std::size_t>(nl_.wall_index[uk])];
      if (stats && w.distance(sys_.x[i]) < sys_.radius[i])
        contacts.push_back({sys_.id[i], -1 - nl_.wall_index[uk], stats->wall_fn[uk]});
    }
  }
  // One rank holds everything already: moved, not copied through the byte buffers of a
  // gather (for 39k particles that was 40 MB of peak memory, bench/RESULTS.md).
  const auto collect = [&](auto& v) { return comm_.parallel() ? comm_.gather(v) : std::move(v); };
  std::vector<OwnedState> all = collect(mine);
  std::vector<HistoryRecord> all_pairs = collect(pairs), all_walls = collect(walls);
  std::vector<ContactEntry> all_contacts = collect(contacts);
  GatheredState g = std::move(direct);
  if (!comm_.root()) return g;
  std::sort(all.begin(), all.end(),
            [](const OwnedState& a, const OwnedState& b) { return a.p.id < b.p.id; });
  const auto by_ids = [](const auto& u, const auto& v) {
    return u.a != v.a ? u.a < v.a : u.b < v.b;
  };
  std::sort(all_pairs.begin(), all_pairs.end(), by_ids);
  std::sort(all_walls.begin(), all_walls.end(), by_ids);
  std::sort(all_contacts.begin(), all_contacts.end(), by_ids);
  if (comm_.parallel()) {
    g.system.reserve(all.size());
    for (const auto& o : all) {
      g.system.push(o.p);
      g.x_ref.push_back(o.x_ref);
      g.coordination.push_back(o.coordination);
      g.fn_sum.push_back(o.fn_sum);
    }
    g.system.ghost_rank.clear();
  }
  for (const auto& e : all_pairs) {
    g.history.a.push_back(e.a);
    g.history.b.push_back(e.b);
    g.history.xi.push_back(e.xi);
  }
  for (const auto& e : all_walls) {
    g.history.wall_particle.push_back(e.a);
    g.history.wall_index.push_back(e.b);
    g.history.wall_xi.push_back(e.xi);
  }
  for (const auto& c : all_contacts) {
    g.contact_pairs.push_back(c.a);
    g.contact_pairs.push_back(c.b);
    g.contact_fn.push_back(c.fn);
  }
  return g;
}

Thermo Simulation::thermo(const ContactStats& st) const {
  Thermo t;
  double ke = 0, worst = 0;
  long contacts = 0;
  for (std::size_t i = 0; i < sys_.size(); ++i)
    if (!sys_.ghost(i)) ke += 0.5 * sys_.mass[i] * norm2(sys_.v[i]);
  for (std::size_t i = 0; i < sys_.size() && i + 1 < nl_.offset.size(); ++i) {
    if (sys_.ghost(i)) continue;
    for (auto k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (uk >= st.pair_touch.size() || !st.pair_touch[uk]) continue;
      ++contacts;
      const auto j = static_cast<std::size_t>(nl_.partner[uk]);
      const double d = sys_.radius[i] + sys_.radius[j] - norm(sys_.x[i] - sys_.x[j]);
      worst = std::max(worst, d / (2 * std::min(sys_.radius[i], sys_.radius[j])));
    }
  }
  t.kinetic_energy = comm_.sum(ke);
  t.contacts = static_cast<long>(comm_.sum(static_cast<std::int64_t>(contacts)));
  t.max_overlap = comm_.max(worst);
  return t;
}

std::size_t Simulation::bytes() const {
  const auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = cap(sys_.x) + cap(sys_.v) + cap(sys_.omega) + cap(sys_.f) + cap(sys_.torque) +
                  cap(sys_.f_fluid) + cap(sys_.radius) + cap(sys_.mass) + cap(sys_.inv_mass) +
                  cap(sys_.inv_inertia) + cap(sys_.type) + cap(sys_.id) +
                  cap(sys_.drag_coefficient) + cap(sys_.fluid_velocity) + cap(sys_.explicit_force);
  b += nl_.bytes();
  b += contacts_->bytes();
  return b;
}

}  // namespace gd::sim
