#include "sim/dem/contact_history.hpp"

namespace gd::sim {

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
