#include "sim/dem/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace gd::sim {

namespace {

struct PairEntry {
  std::int32_t a, b;
  Vec3 xi;
};

struct WallEntry {
  std::int32_t particle, wall;
  Vec3 xi;
};

struct Kinematics {
  Vec3 x, v, omega;
};

// Bins per rank of the load-balance histogram: cuts fall on bin edges, so this is the
// granularity of the balance (1/256 of a rank's share of the width on average).
constexpr int kBinsPerRank = 256;

}  // namespace

int Decomposition::bin(double x) const {
  const double u = std::floor((x - lo_) / (hi_ - lo_) * bins_);
  return u >= 0 ? (u < bins_ ? static_cast<int>(u) : bins_ - 1) : 0;
}

int Decomposition::owner(double x) const {
  const int b = bin(x);
  // The last r with bin_cut_[r] <= b.
  const auto it = std::upper_bound(bin_cut_.begin(), bin_cut_.end() - 1, b);
  return static_cast<int>(it - bin_cut_.begin()) - 1;
}

void Decomposition::ranks_near(double x, int& first, int& last) const {
  // Slabs are ordered along x, so the ranks within ±margin of x are contiguous.
  first = owner(x - margin_);
  last = owner(x + margin_);
}

std::vector<double> Decomposition::cuts() const {
  std::vector<double> c;
  for (std::size_t r = 0; r < bin_cut_.size(); ++r)
    c.push_back(r == 0                     ? -std::numeric_limits<double>::infinity()
                : r + 1 == bin_cut_.size() ? std::numeric_limits<double>::infinity()
                                           : lo_ + (hi_ - lo_) * bin_cut_[r] / bins_);
  return c;
}

void Decomposition::redistribute(System& s, ContactHistory& history, double r_max, double skin) {
  const int nr = comm_.size(), me = comm_.rank();
  // 1. Owned particles only.
  {
    std::vector<char> keep(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) keep[i] = !s.ghost(i);
    s.keep_only(keep);
  }
  // 2. The cuts: x-quantiles of the particles, from an exact (integer) histogram, so every
  // rank computes the same.
  if (box_.width > 0) {
    lo_ = 0;
    hi_ = box_.width;
  } else {
    double l = std::numeric_limits<double>::infinity(), h = -l;
    for (const auto& p : s.x) {
      l = std::min(l, p.x);
      h = std::max(h, p.x);
    }
    lo_ = -comm_.max(-l);
    hi_ = comm_.max(h);
    if (!(hi_ > lo_)) hi_ = lo_ + 1;
  }
  bins_ = kBinsPerRank * nr;
  std::vector<std::int64_t> hist(static_cast<std::size_t>(bins_), 0);
  for (const auto& p : s.x) ++hist[static_cast<std::size_t>(bin(p.x))];
  comm_.sum_in_place(hist);
  std::int64_t total = 0;
  for (auto c : hist) total += c;
  bin_cut_.assign(static_cast<std::size_t>(nr) + 1, bins_);
  bin_cut_[0] = 0;
  {
    std::int64_t below = 0;
    int r = 1;
    for (int b = 0; b < bins_ && r < nr; ++b) {
      while (r < nr && below >= total * r / nr) bin_cut_[static_cast<std::size_t>(r++)] = b;
      below += hist[static_cast<std::size_t>(b)];
    }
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
    const int d = owner(s.x[i].x);
    dest[s.id[i]] = d;
    migrated_ += distributed_ && d != me;
    out[static_cast<std::size_t>(d)].push_back(s.particle(i));
  }
  std::vector<std::vector<PairEntry>> hp(nru);
  for (std::size_t e = 0; e < history.pair_count(); ++e) {
    const auto da = dest.find(history.a[e]), db = dest.find(history.b[e]);
    const PairEntry pe{history.a[e], history.b[e], history.xi[e]};
    if (da != dest.end()) hp[static_cast<std::size_t>(da->second)].push_back(pe);
    if (db != dest.end() && (da == dest.end() || db->second != da->second))
      hp[static_cast<std::size_t>(db->second)].push_back(pe);
  }
  std::vector<std::vector<WallEntry>> hw(nru);
  for (std::size_t e = 0; e < history.wall_count(); ++e)
    if (const auto d = dest.find(history.wall_particle[e]); d != dest.end())
      hw[static_cast<std::size_t>(d->second)].push_back(
          {history.wall_particle[e], history.wall_index[e], history.wall_xi[e]});
  distributed_ = true;
  const auto in = comm_.exchange(out);
  const auto in_hp = comm_.exchange(hp);
  const auto in_hw = comm_.exchange(hw);
  s = System{};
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
      history.wall_particle.push_back(e.particle);
      history.wall_index.push_back(e.wall);
      history.wall_xi.push_back(e.xi);
    }

  // 4. Ghosts.
  std::vector<std::vector<System::Particle>> gout(nru);
  for (std::size_t i = 0; i < s.size(); ++i) {
    int first = 0, last = 0;
    ranks_near(s.x[i].x, first, last);
    for (int r = first; r <= last; ++r)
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
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.ghost(i)) {
      recv_[static_cast<std::size_t>(s.ghost_rank[i])].push_back(static_cast<std::int32_t>(i));
      continue;
    }
    int first = 0, last = 0;
    ranks_near(s.x[i].x, first, last);
    for (int r = first; r <= last; ++r)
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
