#include "sim/dem/contact_traversal.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace gd::sim {

// Contacts are evaluated in batches: each contact's inputs are gathered into arrays, the law
// runs over all lanes at once — the compiler vectorizes these loops; a contact is a long chain
// of dependent square roots and divisions, and only many contacts side by side keep the units
// busy — and the results are scattered. Every lane performs the same IEEE operations whatever
// its position, batch or thread, so batching changes no result bit.
constexpr std::size_t kBatch = 64;

struct alignas(64) ContactBatch {
  // Pair geometry inputs (walls fill the law inputs directly)
  double dx[kBatch], dy[kBatch], dz[kBatch];  // x_i − x_j
  double ri[kBatch], rj[kBatch], mi[kBatch], mj[kBatch];
  double wix[kBatch], wiy[kBatch], wiz[kBatch];  // ω_i
  double wjx[kBatch], wjy[kBatch], wjz[kBatch];  // ω_j
  // Law inputs
  double nx[kBatch], ny[kBatch], nz[kBatch];  // unit normal, from j (or the wall) to i
  double delta[kBatch], rstar[kBatch], mstar[kBatch];
  double cri[kBatch];                            // contact arm R − δ/2
  double wrx[kBatch], wry[kBatch], wrz[kBatch];  // cr_i ω_i
  // Law inputs
  double vx[kBatch], vy[kBatch], vz[kBatch];  // v_i − v_j
  double hx[kBatch], hy[kBatch], hz[kBatch];  // ξ, updated in place
  std::int32_t pair[kBatch];                  // type-pair index into the coefficient table
  std::int32_t slot[kBatch];                  // list slot of each lane
  std::int32_t pre[kBatch];  // ≥ 0: computed already (cross-chunk result index), −1: compute
  // Outputs
  double fx[kBatch], fy[kBatch], fz[kBatch];     // force on i
  double tix[kBatch], tiy[kBatch], tiz[kBatch];  // cr_i (n × F_t)
  double tjx[kBatch], tjy[kBatch], tjz[kBatch];  // cr_j (n × F_t)
  double fn[kBatch];
};

namespace {

using Batch = ContactBatch;

inline double keep_if(double v, bool keep) {
  const std::uint64_t mask = ~(static_cast<std::uint64_t>(keep) - 1);
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) & mask);
}

// Law for lane l, given the contact's geometry: F_n from the normal sub-model, F_t from the
// tangential one at the contact point's slip velocity v_t − (cr_i ω_i + cr_j ω_j) × n.
template <class Law>
inline void law_lane(Batch& b, std::size_t l, const typename Law::Coefficients& c, double dt,
                     double nx, double ny, double nz, double delta, double r_star, double m_star,
                     double cri, double crj, double wrx, double wry, double wrz) {
  const double vrx = b.vx[l], vry = b.vy[l], vrz = b.vz[l];
  const double vn = vrx * nx + vry * ny + vrz * nz;
  const NormalTerms t = Law::Normal::terms(c.normal, delta, r_star, m_star, vn);
  const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
  const Vec3 vtr{vtx - (wry * nz - wrz * ny), vty - (wrz * nx - wrx * nz),
                 vtz - (wrx * ny - wry * nx)};
  const Vec3 ft = Law::Tangential::force(t, c.mu, dt, {nx, ny, nz}, vtr, b.hx[l], b.hy[l], b.hz[l]);
  b.fx[l] = t.fn * nx + ft.x;
  b.fy[l] = t.fn * ny + ft.y;
  b.fz[l] = t.fn * nz + ft.z;
  // n × F_t; the torques are −cr_i (n × F_t) on i and −cr_j (n × F_t) on j
  const double tx = ny * ft.z - nz * ft.y, ty = nz * ft.x - nx * ft.z, tz = nx * ft.y - ny * ft.x;
  b.tix[l] = cri * tx;
  b.tiy[l] = cri * ty;
  b.tiz[l] = cri * tz;
  b.tjx[l] = crj * tx;
  b.tjy[l] = crj * ty;
  b.tjz[l] = crj * tz;
  b.fn[l] = t.fn;
}

// Pairs: the geometry from the two spheres (one division serves 1/r, R* and m*), then the law.
template <class Law>
void pair_law(Batch& b, std::size_t count, const typename Law::Coefficients* table, double dt) {
#pragma omp simd
  for (std::size_t l = 0; l < count; ++l) {
    const double ri = b.ri[l], rj = b.rj[l], mi = b.mi[l], mj = b.mj[l];
    const double radsum = ri + rj, msum = mi + mj;
    const double r = std::sqrt(b.dx[l] * b.dx[l] + b.dy[l] * b.dy[l] + b.dz[l] * b.dz[l]);
    const double inv = 1.0 / (r * radsum * msum);
    const double rinv = inv * radsum * msum;
    const double delta = radsum - r;
    const double cri = ri - 0.5 * delta;
    const double crj = rj - 0.5 * delta;
    law_lane<Law>(b, l, table[b.pair[l]], dt, b.dx[l] * rinv, b.dy[l] * rinv, b.dz[l] * rinv, delta,
                  ri * rj * (r * msum * inv), mi * mj * (r * radsum * inv), cri, crj,
                  cri * b.wix[l] + crj * b.wjx[l], cri * b.wiy[l] + crj * b.wjy[l],
                  cri * b.wiz[l] + crj * b.wjz[l]);
  }
}

// Walls: the geometry is in the lanes already (R* = R_i, m* = m_i).
template <class Law>
void wall_law(Batch& b, std::size_t count, const typename Law::Coefficients* table, double dt) {
#pragma omp simd
  for (std::size_t l = 0; l < count; ++l)
    law_lane<Law>(b, l, table[b.pair[l]], dt, b.nx[l], b.ny[l], b.nz[l], b.delta[l], b.rstar[l],
                  b.mstar[l], b.cri[l], 0.0, b.wrx[l], b.wry[l], b.wrz[l]);
}

// Turns pair slots, visited in order, into batch lanes: each touching pair becomes a lane, and
// every full batch (and the last, partial one) is completed and handed to flush(batch, lanes).
// add() tests the contact itself, records it in nl.touching and (contact.history_reset =
// "separation", the default) resets the history of pairs apart, branch-free: about half the
// candidates touch, so a branch would be mispredicted all the time. LIGGGHTS instead keeps a
// separated pair's history until the next neighbour-list rebuild ("rebuild": Simulation drops
// it there); docs/contact-history.md says why ours is the default. add_given() takes a slot
// computed elsewhere with its result index and whether it touched.
template <std::size_t kHistory, class Flush>
class PairScanner {
 public:
  PairScanner(const System& s, NeighborList& nl, int ntypes, Batch& b, Flush& flush,
              bool reset_on_separation)
      : s_(s), nl_(nl), ntypes_(ntypes), b_(b), flush_(flush), reset_(reset_on_separation) {}

  // `tag` is kept in the lane's `pre` (phase 1 stores its result index there).
  void add(std::size_t k, std::int32_t tag = -1) {
    const auto i = static_cast<std::size_t>(nl_.owner[k]);
    const auto j = static_cast<std::size_t>(nl_.partner[k]);
    const double d2 = lane(k, i, j, tag);
    const double rs = s_.radius[i] + s_.radius[j];
    const bool touch = d2 < rs * rs;
    nl_.touching[k] = touch;
    if constexpr (kHistory > 0) {
      // A pair apart gets its history reset (a select, not a branch).
      const bool keep = touch || !reset_;
      Vec3& h = nl_.history[k];
      h = {keep_if(h.x, keep), keep_if(h.y, keep), keep_if(h.z, keep)};
    }
    advance(touch);
  }
  void add_given(std::size_t k, std::int32_t pre, bool touch) {
    lane(k, static_cast<std::size_t>(nl_.owner[k]), static_cast<std::size_t>(nl_.partner[k]), pre);
    advance(touch);
  }
  void finish() {
    if (lane_) flush();
  }

 private:
  // Writes slot k's geometry inputs into the current lane; returns |x_i − x_j|².
  double lane(std::size_t k, std::size_t i, std::size_t j, std::int32_t pre) {
    const Vec3 d = s_.x[i] - s_.x[j];
    b_.dx[lane_] = d.x;
    b_.dy[lane_] = d.y;
    b_.dz[lane_] = d.z;
    b_.ri[lane_] = s_.radius[i];
    b_.rj[lane_] = s_.radius[j];
    b_.slot[lane_] = static_cast<std::int32_t>(k);
    b_.pre[lane_] = pre;
    return dot(d, d);
  }
  void advance(bool touch) {
    lane_ += touch;
    if (lane_ == kBatch) flush();
  }
  // A frozen particle (inv_mass 0, packing preparation) counts as immovable, as in LIGGGHTS'
  // freeze: m* = m_i m_j / (m_i + m_j) then rounds to the moving partner's mass (2^64 times
  // heavier is exactly that within the rounding), so damping is that of a wall, not of a pair
  // of equals (which would make the effective e √2 too close to 1 during fill and top-up).
  double contact_mass(std::size_t i) const {
    return s_.inv_mass[i] == 0 ? s_.mass[i] * 0x1p64 : s_.mass[i];
  }
  // The rest of each lane's inputs, the geometry, then the caller's flush.
  void flush() {
    for (std::size_t l = 0; l < lane_; ++l) {
      const auto k = static_cast<std::size_t>(b_.slot[l]);
      const auto i = static_cast<std::size_t>(nl_.owner[k]);
      const auto j = static_cast<std::size_t>(nl_.partner[k]);
      const Vec3 vi = s_.v[i], vj = s_.v[j];
      const Vec3 wi = s_.omega[i], wj = s_.omega[j];
      const Vec3 h = kHistory > 0 ? nl_.history[k] : Vec3{};
      b_.vx[l] = vi.x - vj.x;
      b_.vy[l] = vi.y - vj.y;
      b_.vz[l] = vi.z - vj.z;
      b_.wix[l] = wi.x;
      b_.wiy[l] = wi.y;
      b_.wiz[l] = wi.z;
      b_.wjx[l] = wj.x;
      b_.wjy[l] = wj.y;
      b_.wjz[l] = wj.z;
      b_.hx[l] = h.x;
      b_.hy[l] = h.y;
      b_.hz[l] = h.z;
      b_.mi[l] = contact_mass(i);
      b_.mj[l] = contact_mass(j);
      b_.pair[l] = s_.type[i] * ntypes_ + s_.type[j];
    }
    flush_(b_, lane_);
    lane_ = 0;
  }
  const System& s_;
  NeighborList& nl_;
  int ntypes_;
  Batch& b_;
  Flush& flush_;
  bool reset_;
  std::size_t lane_ = 0;
};

// The same for particle–wall slots (R* = R_i, m* = m_i, the wall at rest).
template <std::size_t kHistory, class Flush>
class WallScanner {
 public:
  WallScanner(const System& s, NeighborList& nl, const WallSet& walls, int row, Batch& b,
              Flush& flush)
      : s_(s), nl_(nl), walls_(walls), row_(row), b_(b), flush_(flush) {}

  void add(std::size_t k) {
    const auto i = static_cast<std::size_t>(nl_.wall_owner[k]);
    const PlaneWall& w = walls_[static_cast<std::size_t>(nl_.wall_index[k])];
    const double ri = s_.radius[i];
    const double dist = w.distance(s_.x[i]);
    const double delta = ri - dist;
    b_.nx[lane_] = w.normal.x;
    b_.ny[lane_] = w.normal.y;
    b_.nz[lane_] = w.normal.z;
    b_.delta[lane_] = delta;
    b_.cri[lane_] = ri - 0.5 * delta;
    b_.slot[lane_] = static_cast<std::int32_t>(k);
    const bool touch = dist < ri;
    if constexpr (kHistory > 0) {
      Vec3* const h = touch ? &scratch_ : &nl_.wall_history[k];
      *h = {};
    }
    lane_ += touch;
    if (lane_ == kBatch) flush();
  }
  void finish() {
    if (lane_) flush();
  }

 private:
  void flush() {
    for (std::size_t l = 0; l < lane_; ++l) {
      const auto k = static_cast<std::size_t>(b_.slot[l]);
      const auto i = static_cast<std::size_t>(nl_.wall_owner[k]);
      const Vec3 v = s_.v[i], w = s_.omega[i];
      const Vec3 h = kHistory > 0 ? nl_.wall_history[k] : Vec3{};
      const double cr = b_.cri[l];
      b_.rstar[l] = s_.radius[i];
      b_.mstar[l] = s_.mass[i];
      b_.vx[l] = v.x;
      b_.vy[l] = v.y;
      b_.vz[l] = v.z;
      b_.wrx[l] = cr * w.x;
      b_.wry[l] = cr * w.y;
      b_.wrz[l] = cr * w.z;
      b_.hx[l] = h.x;
      b_.hy[l] = h.y;
      b_.hz[l] = h.z;
      b_.pair[l] = row_ + s_.type[i];
    }
    flush_(b_, lane_);
    lane_ = 0;
  }
  const System& s_;
  NeighborList& nl_;
  const WallSet& walls_;
  int row_;
  Batch& b_;
  Flush& flush_;
  std::size_t lane_ = 0;
  Vec3 scratch_;
};

// Thread th's share: particles [a, e) and their owned slots [k0, k1).
struct Chunk {
  std::size_t n, nth;
  std::size_t a, e, k0, k1;
  Chunk(std::size_t n_, const NeighborList& nl, std::size_t th, std::size_t nth_)
      : n(n_),
        nth(nth_),
        a(begin(th)),
        e(begin(th + 1)),
        k0(static_cast<std::size_t>(nl.offset[a])),
        k1(static_cast<std::size_t>(nl.offset[e])) {}
  std::size_t begin(std::size_t t) const { return n * t / nth; }
};

void prepare_stats(ContactStats* stats, const System& s, const NeighborList& nl) {
  stats->coordination.assign(s.size(), 0);
  stats->fn_sum.assign(s.size(), 0.0);
  stats->pair_fn.assign(nl.pair_count(), 0.0);
  stats->pair_touch.assign(nl.pair_count(), 0);
  stats->wall_fn.assign(nl.wall_index.size(), 0.0);
}

}  // namespace

// Every particle's force is the sum, from zero, of: its pairs as partner (ascending slot), its
// pairs as owner (ascending slot), its walls (ascending). One thread meets them exactly so in a
// loop over the slots that adds each pair's force to both particles. With T threads the
// particles are cut into T contiguous chunks: the pairs whose partner lies in a later chunk are
// computed first and kept; then each thread adds, per particle of its chunk, what such pairs
// from earlier chunks contribute (these slots come first in its order), and runs the one-thread
// loop over its own slots, taking the kept results for its outgoing cross pairs. Same terms in
// the same order: the same bits for any T.
// Phase 1 (several threads only): chunk th's pairs whose partner lies in a later chunk.
template <class Law>
void ContactTraversal<Law>::cross_pairs(System& s, NeighborList& nl, double dt, std::size_t th,
                                        std::size_t nth, int ntypes) {
  const Coefficients* table = table_.data();
  const Chunk chunk(s.size(), nl, th, nth);
  const std::size_t e = chunk.e, k0 = chunk.k0, k1 = chunk.k1;
  Batch& b = batches_[th];
  std::vector<std::int32_t>& cross = cross_slots_[th];
  std::vector<CrossResult>& res = cross_results_[th];
  // 1. This chunk's outgoing cross pairs.
  cross.clear();
  if (nth > 1)
    for (std::size_t k = k0; k < k1; ++k)
      if (static_cast<std::size_t>(nl.partner[k]) >= e)
        cross.push_back(static_cast<std::int32_t>(k));
  res.assign(cross.size(), CrossResult{});
  {
    auto keep = [&](Batch& bb, std::size_t cnt) {
      pair_law<Law>(bb, cnt, table, dt);
      for (std::size_t l = 0; l < cnt; ++l) {
        const auto k = static_cast<std::size_t>(bb.slot[l]);
        CrossResult& r = res[static_cast<std::size_t>(bb.pre[l])];
        r.f = {bb.fx[l], bb.fy[l], bb.fz[l]};
        r.ti = {bb.tix[l], bb.tiy[l], bb.tiz[l]};
        r.tj = {bb.tjx[l], bb.tjy[l], bb.tjz[l]};
        r.fn = bb.fn[l];
        r.touch = 1;
        if constexpr (Law::kHistorySlots > 0) nl.history[k] = {bb.hx[l], bb.hy[l], bb.hz[l]};
      }
    };
    PairScanner<Law::kHistorySlots, decltype(keep)> scan(s, nl, ntypes, b, keep,
                                                         reset_on_separation_);
    for (std::size_t c = 0; c < cross.size(); ++c)
      scan.add(static_cast<std::size_t>(cross[c]), static_cast<std::int32_t>(c));
    scan.finish();
  }
}

// Phase 2: chunk th's particles — incoming cross pairs, its own slots, its walls.
template <class Law>
template <bool kStats>
void ContactTraversal<Law>::chunk(System& s, NeighborList& nl, const WallSet& walls, double dt,
                                  ContactStats* stats, std::size_t th, std::size_t nth, int ntypes,
                                  int wall_type) {
  const Coefficients* table = table_.data();
  const Chunk chunk(s.size(), nl, th, nth);
  const std::size_t a = chunk.a, e = chunk.e, k0 = chunk.k0, k1 = chunk.k1;
  Batch& b = batches_[th];
  std::vector<std::int32_t>& cross = cross_slots_[th];
  std::vector<CrossResult>& res = cross_results_[th];

  // 2. Incoming cross pairs of this chunk's particles, then the one-thread loop.
  for (std::size_t p = a; p < e; ++p) {
    s.f[p] = {};
    s.torque[p] = {};
  }
  if constexpr (kStats) {
    for (std::size_t p = a; p < e; ++p) {
      stats->coordination[p] = 0;
      stats->fn_sum[p] = 0;
    }
  }
  if (th > 0) {
    for (std::size_t p = a; p < e; ++p)
      for (auto q = nl.t_offset[p]; q < nl.t_offset[p + 1]; ++q) {
        const auto k = nl.t_slot[static_cast<std::size_t>(q)];
        const auto owner = static_cast<std::size_t>(nl.owner[static_cast<std::size_t>(k)]);
        if (owner >= a) break;  // the rest come from this chunk
        std::size_t t = 0;
        while (chunk.begin(t + 1) <= owner) ++t;
        const auto& cs = cross_slots_[t];
        const auto pos =
            static_cast<std::size_t>(std::lower_bound(cs.begin(), cs.end(), k) - cs.begin());
        const CrossResult& r = cross_results_[t][pos];
        if (!r.touch) continue;
        s.f[p] -= r.f;
        s.torque[p] -= r.tj;
        if constexpr (kStats) {
          ++stats->coordination[p];
          stats->fn_sum[p] += std::abs(r.fn);
        }
      }
  }
  {
    auto add = [&](Batch& bb, std::size_t cnt) {
      pair_law<Law>(bb, cnt, table, dt);
      for (std::size_t l = 0; l < cnt; ++l) {
        const auto slot = static_cast<std::size_t>(bb.slot[l]);
        const auto i = static_cast<std::size_t>(nl.owner[slot]);
        const auto j = static_cast<std::size_t>(nl.partner[slot]);
        if (bb.pre[l] >= 0) {
          // Outgoing cross pair: only this side; the partner's thread adds the other.
          const CrossResult& r = res[static_cast<std::size_t>(bb.pre[l])];
          s.f[i] += r.f;
          s.torque[i] -= r.ti;
          if constexpr (kStats) {
            stats->pair_fn[slot] = r.fn;
            stats->pair_touch[slot] = 1;
            ++stats->coordination[i];
            stats->fn_sum[i] += std::abs(r.fn);
          }
          continue;
        }
        const Vec3 f{bb.fx[l], bb.fy[l], bb.fz[l]};
        s.f[i] += f;
        s.f[j] -= f;
        s.torque[i] -= Vec3{bb.tix[l], bb.tiy[l], bb.tiz[l]};
        s.torque[j] -= Vec3{bb.tjx[l], bb.tjy[l], bb.tjz[l]};
        if constexpr (Law::kHistorySlots > 0) nl.history[slot] = {bb.hx[l], bb.hy[l], bb.hz[l]};
        if constexpr (kStats) {
          stats->pair_fn[slot] = bb.fn[l];
          stats->pair_touch[slot] = 1;
          ++stats->coordination[i];
          ++stats->coordination[j];
          stats->fn_sum[i] += std::abs(bb.fn[l]);
          stats->fn_sum[j] += std::abs(bb.fn[l]);
        }
      }
    };
    PairScanner<Law::kHistorySlots, decltype(add)> scan(s, nl, ntypes, b, add,
                                                        reset_on_separation_);
    std::size_t k = k0;
    for (std::size_t ci = 0; ci < cross.size(); ++ci) {
      const auto c = static_cast<std::size_t>(cross[ci]);
      for (; k < c; ++k) scan.add(k);
      scan.add_given(c, static_cast<std::int32_t>(ci), res[ci].touch != 0);
      k = c + 1;
    }
    for (; k < k1; ++k) scan.add(k);
    scan.finish();
  }
  // Walls last, in slot order.
  {
    auto add = [&](Batch& bb, std::size_t cnt) {
      wall_law<Law>(bb, cnt, table, dt);
      for (std::size_t l = 0; l < cnt; ++l) {
        const auto slot = static_cast<std::size_t>(bb.slot[l]);
        const auto i = static_cast<std::size_t>(nl.wall_owner[slot]);
        s.f[i] += Vec3{bb.fx[l], bb.fy[l], bb.fz[l]};
        s.torque[i] -= Vec3{bb.tix[l], bb.tiy[l], bb.tiz[l]};
        if constexpr (Law::kHistorySlots > 0)
          nl.wall_history[slot] = {bb.hx[l], bb.hy[l], bb.hz[l]};
        if constexpr (kStats) {
          stats->wall_fn[slot] = bb.fn[l];
          stats->fn_sum[i] += std::abs(bb.fn[l]);
        }
      }
    };
    WallScanner<Law::kHistorySlots, decltype(add)> scan(s, nl, walls, wall_type * ntypes, b, add);
    const auto w1 = static_cast<std::size_t>(nl.wall_offset[e]);
    for (auto k = static_cast<std::size_t>(nl.wall_offset[a]); k < w1; ++k) scan.add(k);
    scan.finish();
  }
}

template <class Law>
template <bool kStats>
void ContactTraversal<Law>::compute_chunked(System& s, NeighborList& nl, const WallSet& walls,
                                            double dt, ContactStats* stats, int threads, int ntypes,
                                            int wall_type) {
  while (batches_.size() < static_cast<std::size_t>(threads)) batches_.emplace_back();
  cross_slots_.resize(static_cast<std::size_t>(threads));
  cross_results_.resize(static_cast<std::size_t>(threads));
  if (threads == 1) {
    cross_slots_[0].clear();
    cross_results_[0].clear();
    chunk<kStats>(s, nl, walls, dt, stats, 0, 1, ntypes, wall_type);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    const auto nth = static_cast<std::size_t>(omp_get_num_threads());
    const auto th = static_cast<std::size_t>(omp_get_thread_num());
    cross_pairs(s, nl, dt, th, nth, ntypes);
#pragma omp barrier
    chunk<kStats>(s, nl, walls, dt, stats, th, nth, ntypes, wall_type);
  }
}

// The law's coefficients of every type pair, from the materials' (a few entries: cheaper to
// redo each call than to track whether the materials changed).
template <class Law>
void ContactTraversal<Law>::fill_table(const Materials& m, std::vector<Coefficients>& table) const {
  table.resize(m.table().size());
  for (std::size_t k = 0; k < table.size(); ++k)
    table[k] = Law::coefficients(m.table()[k], parameters_);
}

template <class Law>
void ContactTraversal<Law>::compute(System& s, NeighborList& nl, const WallSet& walls,
                                    const Materials& m, double dt, ContactStats* stats,
                                    int threads) {
  fill_table(m, table_);
  if (stats) prepare_stats(stats, s, nl);
  if (nl.touching.size() != nl.pair_count()) nl.touching.assign(nl.pair_count(), 0);
  threads = std::max(1, threads);
  if (stats)
    compute_chunked<true>(s, nl, walls, dt, stats, threads, m.count(), m.wall_type());
  else
    compute_chunked<false>(s, nl, walls, dt, stats, threads, m.count(), m.wall_type());
}

// The work of the normal force from 0 to δ and the tangential spring's ½ k_t |ξ|², with k_t at
// the current overlap; m* as in the force loop.
template <class Law>
ElasticEnergy ContactTraversal<Law>::elastic_energy(const System& s, const NeighborList& nl,
                                                    const WallSet& walls,
                                                    const Materials& m) const {
  std::vector<Coefficients> table;
  fill_table(m, table);
  ElasticEnergy e;
  const auto add = [&](const Coefficients& c, double delta, double r_star, double m_star, Vec3 xi) {
    e.normal += Law::Normal::elastic_energy(c.normal, delta, r_star, m_star);
    const NormalTerms t = Law::Normal::terms(c.normal, delta, r_star, m_star, 0.0);
    e.tangential += Law::Tangential::elastic_energy(t.kt, xi);
  };
  const auto type_pair = [&](int a, int b) {
    return table[static_cast<std::size_t>(a * m.count() + b)];
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const auto j = static_cast<std::size_t>(nl.partner[uk]);
      const double rs = s.radius[i] + s.radius[j];
      const double r = norm(s.x[i] - s.x[j]);
      if (r >= rs) continue;
      add(type_pair(s.type[i], s.type[j]), rs - r, s.radius[i] * s.radius[j] / rs,
          s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]), nl.history[uk]);
    }
    for (auto k = nl.wall_offset[i]; k < nl.wall_offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const double d = walls[static_cast<std::size_t>(nl.wall_index[uk])].distance(s.x[i]);
      if (d >= s.radius[i]) continue;
      add(type_pair(m.wall_type(), s.type[i]), s.radius[i] - d, s.radius[i], s.mass[i],
          nl.wall_history[uk]);
    }
  }
  return e;
}

template <class Law>
ContactTraversal<Law>::ContactTraversal(bool reset_on_separation, LawParameters parameters)
    : reset_on_separation_(reset_on_separation), parameters_(parameters) {}
template <class Law>
ContactTraversal<Law>::~ContactTraversal() = default;

template <class Law>
std::size_t ContactTraversal<Law>::bytes() const {
  const auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = cap(batches_) + cap(cross_slots_) + cap(cross_results_) + cap(table_);
  for (const auto& v : cross_slots_) b += cap(v);
  for (const auto& v : cross_results_) b += cap(v);
  return b;
}

template class ContactTraversal<ContactLaw<NormalHertz, TangentialHistory>>;
template class ContactTraversal<ContactLaw<NormalHertz, TangentialNoHistory>>;
template class ContactTraversal<ContactLaw<NormalHooke, TangentialHistory>>;
template class ContactTraversal<ContactLaw<NormalHooke, TangentialNoHistory>>;

}  // namespace gd::sim
