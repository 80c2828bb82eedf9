#include "sim/dem/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace gd::sim {

namespace {

struct Kinematics {
  Vec3 x, v, omega;
};

// Bins per column (row) of the load-balance histograms: cuts fall on bin edges, so this is the
// granularity of the balance (1/256 of a block's share of the width or height on average).
constexpr int kBinsPerBlock = 256;

}  // namespace

namespace {

int clamp_bin(double u, int bins) {
  return u >= 0 ? (u < bins ? static_cast<int>(u) : bins - 1) : 0;
}

// The last k with cut[k] <= b (cut[0] = 0, cut.back() = bins).
int block_of(const std::vector<int>& cut, int b) {
  const auto it = std::upper_bound(cut.begin(), cut.end() - 1, b);
  return static_cast<int>(it - cut.begin()) - 1;
}

// Cuts of `parts` quantiles of an integer histogram (every rank computes the same).
std::vector<int> quantile_cuts(const std::int64_t* hist, int bins, int parts) {
  std::int64_t total = 0;
  for (int b = 0; b < bins; ++b) total += hist[b];
  std::vector<int> cut(static_cast<std::size_t>(parts) + 1, bins);
  cut[0] = 0;
  std::int64_t below = 0;
  int r = 1;
  for (int b = 0; b < bins && r < parts; ++b) {
    while (r < parts && below >= total * r / parts) cut[static_cast<std::size_t>(r++)] = b;
    below += hist[b];
  }
  return cut;
}

// The particles' extent along one axis over all ranks (every rank gets the same), never empty.
std::pair<double, double> extent(const System& s, double Vec3::*axis, const Communicator& comm) {
  double l = std::numeric_limits<double>::infinity(), h = -l;
  for (const auto& p : s.x) {
    l = std::min(l, p.*axis);
    h = std::max(h, p.*axis);
  }
  l = -comm.max(-l);
  h = comm.max(h);
  if (!(h > l)) h = l + 1;
  return {l, h};
}

}  // namespace

int Decomposition::xbin(double x) const {
  return clamp_bin(std::floor((x - lo_) / (hi_ - lo_) * xbins_), xbins_);
}

int Decomposition::ybin(double y) const {
  return clamp_bin(std::floor((y - ylo_) / (yhi_ - ylo_) * ybins_), ybins_);
}

int Decomposition::column(double x) const {
  return block_of(xcut_, xbin(x));
}

int Decomposition::row(int c, double y) const {
  return py_ == 1 ? 0 : block_of(ycut_[static_cast<std::size_t>(c)], ybin(y));
}

int Decomposition::owner(const Vec3& x) const {
  const int c = column(x.x);
  return c * py_ + row(c, x.y);
}

void Decomposition::ranks_near(const Vec3& x, std::vector<int>& out) const {
  // Columns are ordered along x and each column's rows along y, so the blocks within ±margin
  // are a contiguous run of rows in each of a contiguous run of columns.
  out.clear();
  const int c0 = column(x.x - margin_), c1 = column(x.x + margin_);
  for (int c = c0; c <= c1; ++c) {
    const int r0 = row(c, x.y - margin_), r1 = row(c, x.y + margin_);
    for (int r = r0; r <= r1; ++r) out.push_back(c * py_ + r);
  }
}

void Decomposition::redistribute(System& s, ContactHistory& history, double r_max, double skin) {
  const int nr = comm_.size(), me = comm_.rank();
  // 1. Owned particles only.
  {
    std::vector<char> keep(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) keep[i] = !s.ghost(i);
    s.keep_only(keep);
  }
  // 2. The cuts: quantiles of the particles from exact (integer) histograms, so every rank
  // computes the same: the columns' x-cuts, then each column's y-cuts.
  std::tie(ylo_, yhi_) = extent(s, &Vec3::y, comm_);
  if (box_.width > 0) {
    lo_ = 0;
    hi_ = box_.width;
  } else {
    std::tie(lo_, hi_) = extent(s, &Vec3::x, comm_);
  }
  // The grid: of the factorizations nr = px × py with py ≤ px, the one whose cuts are the
  // shortest, (px − 1) bed heights plus (py − 1) widths (the ghosts sit along them); the
  // first found on a tie, the one with the most columns.
  px_ = nr;
  py_ = 1;
  {
    const double H = yhi_ - ylo_, W = hi_ - lo_;
    double best = (nr - 1) * H;
    for (int py = 2; py * py <= nr; ++py)
      if (nr % py == 0 && (nr / py - 1) * H + (py - 1) * W < best) {
        best = (nr / py - 1) * H + (py - 1) * W;
        px_ = nr / py;
        py_ = py;
      }
  }
  xbins_ = kBinsPerBlock * px_;
  ybins_ = kBinsPerBlock * py_;
  {
    std::vector<std::int64_t> hist(static_cast<std::size_t>(xbins_), 0);
    for (const auto& p : s.x) ++hist[static_cast<std::size_t>(xbin(p.x))];
    comm_.sum_in_place(hist);
    xcut_ = quantile_cuts(hist.data(), xbins_, px_);
  }
  ycut_.assign(static_cast<std::size_t>(px_), {});
  if (py_ > 1) {
    const auto yb = static_cast<std::size_t>(ybins_);
    std::vector<std::int64_t> hist(static_cast<std::size_t>(px_) * yb, 0);
    for (const auto& p : s.x)
      ++hist[static_cast<std::size_t>(column(p.x)) * yb + static_cast<std::size_t>(ybin(p.y))];
    comm_.sum_in_place(hist);
    for (int c = 0; c < px_; ++c)
      ycut_[static_cast<std::size_t>(c)] =
          quantile_cuts(hist.data() + static_cast<std::size_t>(c) * yb, ybins_, py_);
  }
  // A pair with an owned particle is at most 2 R_max + skin apart (in x too); the slack covers
  // the rounding of bin().
  margin_ = (2 * r_max + skin) * (1 + 1e-6);

  // 3. Migration, with the histories: an entry goes wherever one of its particles goes (the
  // pair's owners held it identically).
  const auto nru = static_cast<std::size_t>(nr);
  std::vector<std::vector<System::Particle>> out(nru);
  std::unordered_map<std::int32_t, int> dest;
  dest.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int d = owner(s.x[i]);
    dest[s.id[i]] = d;
    migrated_ += distributed_ && d != me;
    out[static_cast<std::size_t>(d)].push_back(s.particle(i));
  }
  std::vector<std::vector<HistoryRecord>> hp(nru);
  for (std::size_t e = 0; e < history.pair_count(); ++e) {
    const auto da = dest.find(history.a[e]), db = dest.find(history.b[e]);
    const HistoryRecord pe{history.a[e], history.b[e], history.xi[e]};
    if (da != dest.end()) hp[static_cast<std::size_t>(da->second)].push_back(pe);
    if (db != dest.end() && (da == dest.end() || db->second != da->second))
      hp[static_cast<std::size_t>(db->second)].push_back(pe);
  }
  std::vector<std::vector<HistoryRecord>> hw(nru);
  for (std::size_t e = 0; e < history.wall_count(); ++e)
    if (const auto d = dest.find(history.wall_particle[e]); d != dest.end())
      hw[static_cast<std::size_t>(d->second)].push_back(
          {history.wall_particle[e], history.wall_index[e], history.wall_xi[e]});
  distributed_ = true;
  const auto in = comm_.exchange(out);
  const auto in_hp = comm_.exchange(hp);
  const auto in_hw = comm_.exchange(hw);
  const bool fluid_terms = s.fluid_terms;
  s = System{};
  if (!fluid_terms) s.drop_fluid_terms();
  s.ghost_rank.clear();
  for (const auto& v : in)
    for (const auto& p : v) s.push(p);
  history = ContactHistory{};
  for (const auto& v : in_hp)
    for (const auto& e : v) {
      history.a.push_back(e.a);
      history.b.push_back(e.b);
      history.xi.push_back(e.xi);
    }
  for (const auto& v : in_hw)
    for (const auto& e : v) {
      history.wall_particle.push_back(e.a);
      history.wall_index.push_back(e.b);
      history.wall_xi.push_back(e.xi);
    }

  // 4. Ghosts.
  std::vector<std::vector<System::Particle>> gout(nru);
  std::vector<int> near;
  for (std::size_t i = 0; i < s.size(); ++i) {
    ranks_near(s.x[i], near);
    for (const int r : near)
      if (r != me) gout[static_cast<std::size_t>(r)].push_back(s.particle(i));
  }
  const auto gin = comm_.exchange(gout);
  ghost_count_ = 0;
  for (std::size_t r = 0; r < nru; ++r)
    for (const auto& p : gin[r]) {
      s.push(p, static_cast<std::int32_t>(r));
      ++ghost_count_;
    }
}

void Decomposition::index_ghosts(const System& s) {
  const int me = comm_.rank();
  const auto nru = static_cast<std::size_t>(comm_.size());
  // The build sorted both sides by (cell, id), so a sender's owned particles and the receiver's
  // ghosts from it come in the same order.
  send_.assign(nru, {});
  recv_.assign(nru, {});
  std::vector<int> near;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.ghost(i)) {
      recv_[static_cast<std::size_t>(s.ghost_rank[i])].push_back(static_cast<std::int32_t>(i));
      continue;
    }
    ranks_near(s.x[i], near);
    for (const int r : near)
      if (r != me) send_[static_cast<std::size_t>(r)].push_back(static_cast<std::int32_t>(i));
  }
}

void Decomposition::refresh(System& s) const {
  const auto nru = static_cast<std::size_t>(comm_.size());
  std::vector<std::vector<Kinematics>> out(nru);
  for (std::size_t r = 0; r < nru; ++r) {
    out[r].reserve(send_[r].size());
    for (auto i : send_[r]) {
      const auto u = static_cast<std::size_t>(i);
      out[r].push_back({s.x[u], s.v[u], s.omega[u]});
    }
  }
  // Each rank knows what its neighbours send it (the lists of the last rebuild): messages to
  // and from those ranks only.
  std::vector<std::size_t> count(nru);
  for (std::size_t r = 0; r < nru; ++r) count[r] = recv_[r].size();
  const auto in = comm_.exchange_known(out, count);
  for (std::size_t r = 0; r < nru; ++r) {
    if (in[r].size() != recv_[r].size())
      throw std::logic_error("ghost refresh: the ranks disagree on the ghost lists");
    for (std::size_t k = 0; k < in[r].size(); ++k) {
      const auto u = static_cast<std::size_t>(recv_[r][k]);
      s.x[u] = in[r][k].x;
      s.v[u] = in[r][k].v;
      s.omega[u] = in[r][k].omega;
    }
  }
}

}  // namespace gd::sim
