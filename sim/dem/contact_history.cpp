#include "sim/dem/contact_history.hpp"

namespace gd::sim {

ContactHistory ContactHistory::remapped(const std::vector<std::int32_t>& new_id,
                                        ContactHistory* rest) const {
  ContactHistory out;
  for (std::size_t e = 0; e < pair_count(); ++e) {
    const auto na = new_id[static_cast<std::size_t>(a[e])];
    const auto nb = new_id[static_cast<std::size_t>(b[e])];
    const bool in = na >= 0 && nb >= 0;
    if (!in && !rest) continue;
    ContactHistory& h = in ? out : *rest;
    h.a.push_back(in ? na : a[e]);
    h.b.push_back(in ? nb : b[e]);
    h.xi.push_back(xi[e]);
  }
  for (std::size_t e = 0; e < wall_count(); ++e) {
    const auto np = new_id[static_cast<std::size_t>(wall_particle[e])];
    if (np < 0 && !rest) continue;
    ContactHistory& h = np >= 0 ? out : *rest;
    h.wall_particle.push_back(np >= 0 ? np : wall_particle[e]);
    h.wall_index.push_back(wall_index[e]);
    h.wall_xi.push_back(wall_xi[e]);
  }
  return out;
}

void ContactHistory::append(const ContactHistory& o) {
  a.insert(a.end(), o.a.begin(), o.a.end());
  b.insert(b.end(), o.b.begin(), o.b.end());
  xi.insert(xi.end(), o.xi.begin(), o.xi.end());
  wall_particle.insert(wall_particle.end(), o.wall_particle.begin(), o.wall_particle.end());
  wall_index.insert(wall_index.end(), o.wall_index.begin(), o.wall_index.end());
  wall_xi.insert(wall_xi.end(), o.wall_xi.begin(), o.wall_xi.end());
}

void ContactHistory::keep_walls_below(std::int32_t n) {
  std::size_t o = 0;
  for (std::size_t e = 0; e < wall_count(); ++e)
    if (wall_index[e] < n) {
      wall_particle[o] = wall_particle[e];
      wall_index[o] = wall_index[e];
      wall_xi[o] = wall_xi[e];
      ++o;
    }
  wall_particle.resize(o);
  wall_index.resize(o);
  wall_xi.resize(o);
}

namespace {

// Counting sort of (key, partner, value) triples into per-key CSR, keeping input order.
void to_csr(const std::vector<std::int32_t>& key, const std::vector<std::int32_t>& partner,
            const std::vector<Vec3>& value, std::size_t n, std::vector<std::int32_t>& offset,
            std::vector<std::int32_t>& out_partner, std::vector<Vec3>& out_value) {
  offset.assign(n + 1, 0);
  for (auto k : key)
    if (k >= 0 && static_cast<std::size_t>(k) < n) ++offset[static_cast<std::size_t>(k) + 1];
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  out_partner.resize(static_cast<std::size_t>(offset[n]));
  out_value.resize(static_cast<std::size_t>(offset[n]));
  std::vector<std::int32_t> fill(offset.begin(), offset.end() - 1);
  for (std::size_t e = 0; e < key.size(); ++e) {
    const auto k = key[e];
    if (k < 0 || static_cast<std::size_t>(k) >= n) continue;
    const auto slot = static_cast<std::size_t>(fill[static_cast<std::size_t>(k)]++);
    out_partner[slot] = partner[e];
    out_value[slot] = value[e];
  }
}

}  // namespace

HistoryLookup::HistoryLookup(const ContactHistory& h, std::size_t n) {
  to_csr(h.a, h.b, h.xi, n, offset_, partner_, xi_);
  to_csr(h.wall_particle, h.wall_index, h.wall_xi, n, w_offset_, w_index_, w_xi_);
}

Vec3 HistoryLookup::pair(std::int32_t a, std::int32_t b) const {
  const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
  for (auto k = offset_[ua]; k < offset_[ua + 1]; ++k)
    if (partner_[static_cast<std::size_t>(k)] == b) return xi_[static_cast<std::size_t>(k)];
  for (auto k = offset_[ub]; k < offset_[ub + 1]; ++k)
    if (partner_[static_cast<std::size_t>(k)] == a) return -xi_[static_cast<std::size_t>(k)];
  return {};
}

Vec3 HistoryLookup::wall(std::int32_t particle, std::int32_t wall) const {
  const auto u = static_cast<std::size_t>(particle);
  for (auto k = w_offset_[u]; k < w_offset_[u + 1]; ++k)
    if (w_index_[static_cast<std::size_t>(k)] == wall) return w_xi_[static_cast<std::size_t>(k)];
  return {};
}

}  // namespace gd::sim
