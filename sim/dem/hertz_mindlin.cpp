#include "sim/dem/hertz_mindlin.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace gd::sim {

namespace {

struct ContactOut {
  Vec3 f;    // force on the owner (i, or the particle of a wall contact)
  Vec3 tor;  // n × F_t; the torques are −cr_i·tor on i and −cr_j·tor on j
  double fn;
};

// The law of the header for one touching contact. n points from j (or the wall) to i;
// vr = v_i − v_j; wr = cr_i ω_i + cr_j ω_j; xi is the contact's history, updated in place.
inline ContactOut hertz_mindlin(Vec3 n, double delta, Vec3 vr, Vec3 wr, double r_star,
                                double m_star, const PairCoefficients& c, double dt, Vec3& xi) {
  const double a = std::sqrt(r_star * delta);
  const double kn = c.kn_c * a;
  const double kt = c.kt_c * a;
  const double sam = std::sqrt(a * m_star);
  const double gn = c.gn_c * sam;
  const double gt = c.gt_c * sam;
  const double vn = dot(vr, n);
  const double fn = kn * delta - gn * vn;
  const Vec3 vt = vr - vn * n;
  const Vec3 vtr = vt - cross(wr, n);
  Vec3 s = xi + vtr * dt;
  s -= dot(s, n) * n;
  Vec3 ft = -kt * s;
  const double f_fric = c.mu * std::abs(fn);
  const double s2 = dot(s, s);
  if (kt * kt * s2 > f_fric * f_fric) {
    const double ratio = f_fric / (kt * std::sqrt(s2));
    ft = ft * ratio;
    s = {-ft.x / kt, -ft.y / kt, -ft.z / kt};
  } else {
    ft -= gt * vtr;
  }
  xi = s;
  return {fn * n + ft, cross(n, ft), fn};
}

// Pair contacts in batches: gather each contact's inputs into arrays, evaluate the law on all
// lanes at once (the compiler vectorizes the loop: every contact is a long chain of dependent
// square roots and divisions, and only many contacts side by side keep the units busy), then
// scatter. Each lane performs exactly the scalar operations of hertz_mindlin(),
// so batching changes no result bit.
constexpr std::size_t kBatch = 64;

}  // namespace

struct alignas(64) ContactBatch {
  // inputs
  double dx[kBatch], dy[kBatch], dz[kBatch];     // x_i − x_j
  double vx[kBatch], vy[kBatch], vz[kBatch];     // v_i − v_j
  double wix[kBatch], wiy[kBatch], wiz[kBatch];  // ω_i
  double wjx[kBatch], wjy[kBatch], wjz[kBatch];  // ω_j
  double hx[kBatch], hy[kBatch], hz[kBatch];     // ξ, updated in place
  double ri[kBatch], rj[kBatch], mi[kBatch], mj[kBatch];
  std::int32_t slot[kBatch];  // half-list slot of each lane
  std::int32_t pair[kBatch];  // type-pair index into the coefficient table
  // outputs
  double fx[kBatch], fy[kBatch], fz[kBatch];     // force on i
  double tix[kBatch], tiy[kBatch], tiz[kBatch];  // cr_i (n × F_t)
  double tjx[kBatch], tjy[kBatch], tjz[kBatch];  // cr_j (n × F_t)
  double fn[kBatch];
};

namespace {

using Batch = ContactBatch;

// The rest of each lane's inputs (the scan already stored x_i − x_j, the radii and the slot).
inline void complete(const System& s, const NeighborList& nl, int nt, std::size_t count, Batch& b) {
  for (std::size_t l = 0; l < count; ++l) {
    const auto k = static_cast<std::size_t>(b.slot[l]);
    const auto i = static_cast<std::size_t>(nl.owner[k]);
    const auto j = static_cast<std::size_t>(nl.partner[k]);
    const Vec3 vi = s.v[i], vj = s.v[j];
    const Vec3 wi = s.omega[i], wj = s.omega[j], h = nl.history[k];
    b.vx[l] = vi.x - vj.x;
    b.vy[l] = vi.y - vj.y;
    b.vz[l] = vi.z - vj.z;
    b.wix[l] = wi.x;
    b.wiy[l] = wi.y;
    b.wiz[l] = wi.z;
    b.wjx[l] = wj.x;
    b.wjy[l] = wj.y;
    b.wjz[l] = wj.z;
    b.hx[l] = h.x;
    b.hy[l] = h.y;
    b.hz[l] = h.z;
    b.mi[l] = s.mass[i];
    b.mj[l] = s.mass[j];
    b.pair[l] = s.type[i] * nt + s.type[j];
  }
}

// Zero unless `keep`, without a branch (+0, so a reset history compares equal to {}).
inline double keep_if(double v, bool keep) {
  const std::uint64_t mask = ~(static_cast<std::uint64_t>(keep) - 1);
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) & mask);
}

// Slots [k0, k1) in order: each touching pair becomes a lane; every full batch (and the last,
// partial one) is completed and handed to flush(batch, lanes). The others' history is reset,
// as LIGGGHTS does when a pair separates. Branch-free per slot: about half the candidates
// touch, so a branch would be mispredicted all the time.
template <class Flush>
inline void scan_pairs(const System& s, NeighborList& nl, int nt, std::size_t k0, std::size_t k1,
                       Batch& b, Flush&& flush) {
  std::size_t lane = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    const auto i = static_cast<std::size_t>(nl.owner[k]);
    const auto j = static_cast<std::size_t>(nl.partner[k]);
    const Vec3 d = s.x[i] - s.x[j];
    const double ri = s.radius[i], rj = s.radius[j];
    const double rs = ri + rj;
    const bool touch = dot(d, d) < rs * rs;
    b.dx[lane] = d.x;
    b.dy[lane] = d.y;
    b.dz[lane] = d.z;
    b.ri[lane] = ri;
    b.rj[lane] = rj;
    b.slot[lane] = static_cast<std::int32_t>(k);
    Vec3& h = nl.history[k];
    h = {keep_if(h.x, touch), keep_if(h.y, touch), keep_if(h.z, touch)};
    lane += touch;
    if (lane == kBatch) {
      complete(s, nl, nt, lane, b);
      flush(b, lane);
      lane = 0;
    }
  }
  if (lane) {
    complete(s, nl, nt, lane, b);
    flush(b, lane);
  }
}

inline void evaluate(Batch& b, std::size_t count, const PairCoefficients* table, double dt) {
#pragma omp simd
  for (std::size_t l = 0; l < count; ++l) {
    const PairCoefficients& c = table[b.pair[l]];
    const double ri = b.ri[l], rj = b.rj[l], mi = b.mi[l], mj = b.mj[l];
    const double radsum = ri + rj, msum = mi + mj;
    const double r = std::sqrt(b.dx[l] * b.dx[l] + b.dy[l] * b.dy[l] + b.dz[l] * b.dz[l]);
    const double inv = 1.0 / (r * radsum * msum);
    const double rinv = inv * radsum * msum;
    const double nx = b.dx[l] * rinv, ny = b.dy[l] * rinv, nz = b.dz[l] * rinv;
    const double delta = radsum - r;
    const double r_star = ri * rj * (r * msum * inv);
    const double m_star = mi * mj * (r * radsum * inv);
    const double cri = ri - 0.5 * delta;
    const double crj = rj - 0.5 * delta;
    const double wrx = cri * b.wix[l] + crj * b.wjx[l];
    const double wry = cri * b.wiy[l] + crj * b.wjy[l];
    const double wrz = cri * b.wiz[l] + crj * b.wjz[l];
    // hertz_mindlin()
    const double a = std::sqrt(r_star * delta);
    const double kn = c.kn_c * a;
    const double kt = c.kt_c * a;
    const double sam = std::sqrt(a * m_star);
    const double gn = c.gn_c * sam;
    const double gt = c.gt_c * sam;
    const double vrx = b.vx[l], vry = b.vy[l], vrz = b.vz[l];
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double fn = kn * delta - gn * vn;
    const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
    // vtr = vt − wr × n
    const double vtrx = vtx - (wry * nz - wrz * ny);
    const double vtry = vty - (wrz * nx - wrx * nz);
    const double vtrz = vtz - (wrx * ny - wry * nx);
    double sx = b.hx[l] + vtrx * dt, sy = b.hy[l] + vtry * dt, sz = b.hz[l] + vtrz * dt;
    const double sn = sx * nx + sy * ny + sz * nz;
    sx -= sn * nx;
    sy -= sn * ny;
    sz -= sn * nz;
    double ftx = -kt * sx, fty = -kt * sy, ftz = -kt * sz;
    const double f_fric = c.mu * std::abs(fn);
    const double s2 = sx * sx + sy * sy + sz * sz;
    const bool slide = kt * kt * s2 > f_fric * f_fric;
    // Both branches, then select (the ratio is only used where s2 > 0).
    const double ratio = f_fric / (kt * std::sqrt(s2));
    const double fsx = ftx * ratio, fsy = fty * ratio, fsz = ftz * ratio;
    ftx = slide ? fsx : ftx - gt * vtrx;
    fty = slide ? fsy : fty - gt * vtry;
    ftz = slide ? fsz : ftz - gt * vtrz;
    b.hx[l] = slide ? -fsx / kt : sx;
    b.hy[l] = slide ? -fsy / kt : sy;
    b.hz[l] = slide ? -fsz / kt : sz;
    b.fx[l] = fn * nx + ftx;
    b.fy[l] = fn * ny + fty;
    b.fz[l] = fn * nz + ftz;
    // n × F_t
    const double tx = ny * ftz - nz * fty, ty = nz * ftx - nx * ftz, tz = nx * fty - ny * ftx;
    b.tix[l] = cri * tx;
    b.tiy[l] = cri * ty;
    b.tiz[l] = cri * tz;
    b.tjx[l] = crj * tx;
    b.tjy[l] = crj * ty;
    b.tjz[l] = crj * tz;
    b.fn[l] = fn;
  }
}

// The wall contacts of particle i; calls emit(slot, out, cr) for each touching one.
template <class Emit>
inline void wall_contacts(const System& s, NeighborList& nl, const WallSet& walls,
                          const PairCoefficients* wall_row, double dt, std::size_t i, Emit&& emit) {
  for (auto k = nl.wall_offset[i]; k < nl.wall_offset[i + 1]; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const PlaneWall& w = walls[static_cast<std::size_t>(nl.wall_index[uk])];
    const double ri = s.radius[i];
    const double dist = w.distance(s.x[i]);
    if (dist >= ri) {
      nl.wall_history[uk] = {};
      continue;
    }
    const double delta = ri - dist;
    const double cr = ri - 0.5 * delta;
    const ContactOut out = hertz_mindlin(w.normal, delta, s.v[i], cr * s.omega[i], ri, s.mass[i],
                                         wall_row[s.type[i]], dt, nl.wall_history[uk]);
    emit(uk, out, cr);
  }
}

void prepare_stats(ContactStats* stats, const System& s, const NeighborList& nl) {
  stats->coordination.assign(s.size(), 0);
  stats->fn_sum.assign(s.size(), 0.0);
  stats->pair_fn.assign(nl.pair_count(), 0.0);
  stats->pair_touch.assign(nl.pair_count(), 0);
  stats->wall_fn.assign(nl.wall_index.size(), 0.0);
}

}  // namespace

// Every particle's force is the sum, from zero, of: its pairs as partner (ascending slot), its
// pairs as owner (ascending slot), its walls (ascending). In slot order the serial loop meets
// them exactly so; the threaded gather replays that order.
template <bool kStats>
void HertzMindlinHistory::compute_serial(System& s, NeighborList& nl, const WallSet& walls,
                                         const Materials& m, double dt, ContactStats* stats) {
  const std::size_t n = s.size();
  std::fill(s.f.begin(), s.f.end(), Vec3{});
  std::fill(s.torque.begin(), s.torque.end(), Vec3{});
  const int nt = m.count();
  const PairCoefficients* table = m.table().data();
  if (batches_.empty()) batches_.emplace_back();
  scan_pairs(s, nl, nt, 0, nl.pair_count(), batches_[0], [&](Batch& b, std::size_t cnt) {
    evaluate(b, cnt, table, dt);
    for (std::size_t l = 0; l < cnt; ++l) {
      const auto k = static_cast<std::size_t>(b.slot[l]);
      const auto i = static_cast<std::size_t>(nl.owner[k]);
      const auto j = static_cast<std::size_t>(nl.partner[k]);
      const Vec3 f{b.fx[l], b.fy[l], b.fz[l]};
      s.f[i] += f;
      s.f[j] -= f;
      s.torque[i] -= Vec3{b.tix[l], b.tiy[l], b.tiz[l]};
      s.torque[j] -= Vec3{b.tjx[l], b.tjy[l], b.tjz[l]};
      nl.history[k] = {b.hx[l], b.hy[l], b.hz[l]};
      if constexpr (kStats) {
        stats->pair_fn[k] = b.fn[l];
        stats->pair_touch[k] = 1;
        ++stats->coordination[i];
        ++stats->coordination[j];
        stats->fn_sum[i] += std::abs(b.fn[l]);
        stats->fn_sum[j] += std::abs(b.fn[l]);
      }
    }
  });
  const PairCoefficients* wall_row = table + m.wall_type() * nt;
  for (std::size_t i = 0; i < n; ++i)
    wall_contacts(s, nl, walls, wall_row, dt, i,
                  [&](std::size_t k, const ContactOut& out, double cr) {
                    s.f[i] += out.f;
                    s.torque[i] -= cr * out.tor;
                    if constexpr (kStats) {
                      stats->wall_fn[k] = out.fn;
                      stats->fn_sum[i] += std::abs(out.fn);
                    }
                  });
}

template <bool kStats>
void HertzMindlinHistory::compute_threaded(System& s, NeighborList& nl, const WallSet& walls,
                                           const Materials& m, double dt, ContactStats* stats,
                                           int threads) {
  const auto n = static_cast<long>(s.size());
  const std::size_t pairs = nl.pair_count();
  const int nt = m.count();
  const PairCoefficients* table = m.table().data();
  const PairCoefficients* wall_row = table + m.wall_type() * nt;
  pair_f_.resize(pairs);
  pair_ti_.resize(pairs);
  pair_tj_.resize(pairs);
  wall_f_.resize(nl.wall_index.size());
  wall_t_.resize(nl.wall_index.size());
  while (batches_.size() < static_cast<std::size_t>(threads)) batches_.emplace_back();
#pragma omp parallel num_threads(threads)
  {
    // Each thread: a contiguous block of slots; every slot's force is stored (zero if apart).
    const auto nth = static_cast<std::size_t>(omp_get_num_threads());
    const auto th = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t k0 = pairs * th / nth, k1 = pairs * (th + 1) / nth;
    std::fill(pair_f_.begin() + static_cast<long>(k0), pair_f_.begin() + static_cast<long>(k1),
              Vec3{});
    std::fill(pair_ti_.begin() + static_cast<long>(k0), pair_ti_.begin() + static_cast<long>(k1),
              Vec3{});
    std::fill(pair_tj_.begin() + static_cast<long>(k0), pair_tj_.begin() + static_cast<long>(k1),
              Vec3{});
    scan_pairs(s, nl, nt, k0, k1, batches_[th], [&](Batch& b, std::size_t cnt) {
      evaluate(b, cnt, table, dt);
      for (std::size_t l = 0; l < cnt; ++l) {
        const auto k = static_cast<std::size_t>(b.slot[l]);
        pair_f_[k] = {b.fx[l], b.fy[l], b.fz[l]};
        pair_ti_[k] = {b.tix[l], b.tiy[l], b.tiz[l]};
        pair_tj_[k] = {b.tjx[l], b.tjy[l], b.tjz[l]};
        nl.history[k] = {b.hx[l], b.hy[l], b.hz[l]};
        if constexpr (kStats) {
          stats->pair_fn[k] = b.fn[l];
          stats->pair_touch[k] = 1;
        }
      }
    });
#pragma omp for schedule(static)
    for (long li = 0; li < n; ++li) {
      const auto i = static_cast<std::size_t>(li);
      for (auto k = nl.wall_offset[i]; k < nl.wall_offset[i + 1]; ++k) {
        wall_f_[static_cast<std::size_t>(k)] = {};
        wall_t_[static_cast<std::size_t>(k)] = {};
      }
      wall_contacts(s, nl, walls, wall_row, dt, i,
                    [&](std::size_t k, const ContactOut& out, double cr) {
                      wall_f_[k] = out.f;
                      wall_t_[k] = cr * out.tor;
                      if constexpr (kStats) stats->wall_fn[k] = out.fn;
                    });
    }
    // (implicit barrier) Gather in the serial loop's order.
#pragma omp for schedule(static)
    for (long lp = 0; lp < n; ++lp) {
      const auto p = static_cast<std::size_t>(lp);
      Vec3 f{}, t{};
      double fn = 0;
      int co = 0;
      for (auto q = nl.t_offset[p]; q < nl.t_offset[p + 1]; ++q) {
        const auto k = static_cast<std::size_t>(nl.t_slot[static_cast<std::size_t>(q)]);
        f -= pair_f_[k];
        t -= pair_tj_[k];
        if constexpr (kStats) {
          co += stats->pair_touch[k];
          fn += std::abs(stats->pair_fn[k]);
        }
      }
      for (auto q = nl.offset[p]; q < nl.offset[p + 1]; ++q) {
        const auto k = static_cast<std::size_t>(q);
        f += pair_f_[k];
        t -= pair_ti_[k];
        if constexpr (kStats) {
          co += stats->pair_touch[k];
          fn += std::abs(stats->pair_fn[k]);
        }
      }
      for (auto q = nl.wall_offset[p]; q < nl.wall_offset[p + 1]; ++q) {
        const auto k = static_cast<std::size_t>(q);
        f += wall_f_[k];
        t -= wall_t_[k];
        if constexpr (kStats) fn += std::abs(stats->wall_fn[k]);
      }
      s.f[p] = f;
      s.torque[p] = t;
      if constexpr (kStats) {
        stats->coordination[p] = co;
        stats->fn_sum[p] = fn;
      }
    }
  }
}

void HertzMindlinHistory::compute(System& s, NeighborList& nl, const WallSet& walls,
                                  const Materials& m, double dt, ContactStats* stats, int threads) {
  if (stats) prepare_stats(stats, s, nl);
  if (threads > 1) {
    if (stats)
      compute_threaded<true>(s, nl, walls, m, dt, stats, threads);
    else
      compute_threaded<false>(s, nl, walls, m, dt, stats, threads);
  } else {
    if (stats)
      compute_serial<true>(s, nl, walls, m, dt, stats);
    else
      compute_serial<false>(s, nl, walls, m, dt, stats);
  }
}

HertzMindlinHistory::HertzMindlinHistory() = default;
HertzMindlinHistory::~HertzMindlinHistory() = default;

std::size_t HertzMindlinHistory::bytes() const {
  const auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return cap(pair_f_) + cap(pair_ti_) + cap(pair_tj_) + cap(wall_f_) + cap(wall_t_) + cap(batches_);
}

}  // namespace gd::sim
