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
  std::int32_t pre[kBatch];   // ≥ 0: computed already (cross-chunk result index), −1: compute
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

// Turns slots, visited in order, into batch lanes: each touching pair becomes a lane, and every
// full batch (and the last, partial one) is completed and handed to flush(batch, lanes). add()
// tests the contact itself, resetting the history of pairs apart (as LIGGGHTS does when a pair
// separates), branch-free: about half the candidates touch, so a branch would be mispredicted
// all the time. add_given() takes a slot computed elsewhere with its result index and whether
// it touched.
template <class Flush>
class Scanner {
 public:
  Scanner(const System& s, NeighborList& nl, int nt, Batch& b, Flush& flush)
      : s_(s), nl_(nl), nt_(nt), b_(b), flush_(flush) {}

  // `tag` is kept in the lane's `pre` (phase 1 stores its result index there).
  void add(std::size_t k, std::int32_t tag = -1) {
    const double d2 = lane(k, tag);
    const auto i = static_cast<std::size_t>(nl_.owner[k]);
    const auto j = static_cast<std::size_t>(nl_.partner[k]);
    const double rs = s_.radius[i] + s_.radius[j];
    const bool touch = d2 < rs * rs;
    Vec3& h = nl_.history[k];
    h = {keep_if(h.x, touch), keep_if(h.y, touch), keep_if(h.z, touch)};
    advance(touch);
  }
  void add_given(std::size_t k, std::int32_t pre, bool touch) {
    lane(k, pre);
    advance(touch);
  }
  void finish() {
    if (lane_) {
      complete(s_, nl_, nt_, lane_, b_);
      flush_(b_, lane_);
      lane_ = 0;
    }
  }

 private:
  // Writes slot k's geometry into the current lane; returns |x_i − x_j|².
  double lane(std::size_t k, std::int32_t pre) {
    const auto i = static_cast<std::size_t>(nl_.owner[k]);
    const auto j = static_cast<std::size_t>(nl_.partner[k]);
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
    if (lane_ == kBatch) {
      complete(s_, nl_, nt_, lane_, b_);
      flush_(b_, lane_);
      lane_ = 0;
    }
  }
  const System& s_;
  NeighborList& nl_;
  int nt_;
  Batch& b_;
  Flush& flush_;
  std::size_t lane_ = 0;
};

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
// pairs as owner (ascending slot), its walls (ascending). One thread meets them exactly so in a
// loop over the slots that adds each pair's force to both particles. With T threads the
// particles are cut into T contiguous chunks: the pairs whose partner lies in a later chunk are
// computed first and kept; then each thread adds, per particle of its chunk, what such pairs
// from earlier chunks contribute (these slots come first in its order), and runs the one-thread
// loop over its own slots, taking the kept results for its outgoing cross pairs. Same terms in
// the same order: the same bits for any T.
template <bool kStats>
void HertzMindlinHistory::compute_chunked(System& s, NeighborList& nl, const WallSet& walls,
                                          const Materials& m, double dt, ContactStats* stats,
                                          int threads) {
  const std::size_t n = s.size();
  const int nt = m.count();
  const PairCoefficients* table = m.table().data();
  const PairCoefficients* wall_row = table + m.wall_type() * nt;
  while (batches_.size() < static_cast<std::size_t>(threads)) batches_.emplace_back();
  cross_slots_.resize(static_cast<std::size_t>(threads));
  cross_results_.resize(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const auto nth = static_cast<std::size_t>(omp_get_num_threads());
    const auto th = static_cast<std::size_t>(omp_get_thread_num());
    const auto chunk_begin = [&](std::size_t t) { return n * t / nth; };
    const std::size_t a = chunk_begin(th), e = chunk_begin(th + 1);
    const auto k0 = static_cast<std::size_t>(nl.offset[a]);
    const auto k1 = static_cast<std::size_t>(nl.offset[e]);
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
        evaluate(bb, cnt, table, dt);
        for (std::size_t l = 0; l < cnt; ++l) {
          const auto k = static_cast<std::size_t>(bb.slot[l]);
          CrossResult& r = res[static_cast<std::size_t>(bb.pre[l])];
          r.f = {bb.fx[l], bb.fy[l], bb.fz[l]};
          r.ti = {bb.tix[l], bb.tiy[l], bb.tiz[l]};
          r.tj = {bb.tjx[l], bb.tjy[l], bb.tjz[l]};
          r.fn = bb.fn[l];
          r.touch = 1;
          nl.history[k] = {bb.hx[l], bb.hy[l], bb.hz[l]};
        }
      };
      Scanner<decltype(keep)> scan(s, nl, nt, b, keep);
      for (std::size_t c = 0; c < cross.size(); ++c)
        scan.add(static_cast<std::size_t>(cross[c]), static_cast<std::int32_t>(c));
      scan.finish();
    }
#pragma omp barrier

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
          while (chunk_begin(t + 1) <= owner) ++t;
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
        evaluate(bb, cnt, table, dt);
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
          nl.history[slot] = {bb.hx[l], bb.hy[l], bb.hz[l]};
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
      Scanner<decltype(add)> scan(s, nl, nt, b, add);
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
    for (std::size_t i = a; i < e; ++i)
      wall_contacts(s, nl, walls, wall_row, dt, i,
                    [&](std::size_t w, const ContactOut& out, double cr) {
                      s.f[i] += out.f;
                      s.torque[i] -= cr * out.tor;
                      if constexpr (kStats) {
                        stats->wall_fn[w] = out.fn;
                        stats->fn_sum[i] += std::abs(out.fn);
                      }
                    });
  }
}

void HertzMindlinHistory::compute(System& s, NeighborList& nl, const WallSet& walls,
                                  const Materials& m, double dt, ContactStats* stats, int threads) {
  if (stats) prepare_stats(stats, s, nl);
  threads = std::max(1, threads);
  if (stats)
    compute_chunked<true>(s, nl, walls, m, dt, stats, threads);
  else
    compute_chunked<false>(s, nl, walls, m, dt, stats, threads);
}

HertzMindlinHistory::HertzMindlinHistory() = default;
HertzMindlinHistory::~HertzMindlinHistory() = default;

std::size_t HertzMindlinHistory::bytes() const {
  const auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = cap(batches_) + cap(cross_slots_) + cap(cross_results_);
  for (const auto& v : cross_slots_) b += cap(v);
  for (const auto& v : cross_results_) b += cap(v);
  return b;
}

}  // namespace gd::sim
