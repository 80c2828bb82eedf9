#include "sim/dem/neighbor_list.hpp"

namespace gd::sim {

ContactHistory NeighborList::export_history(const System& s) const {
  ContactHistory h;
  if (!built_for(s)) return h;
  const Vec3 zero{};
  for (std::size_t i = 0; i + 1 < offset.size(); ++i) {
    for (auto k = offset[i]; k < offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (history[uk] == zero) continue;
      h.a.push_back(s.id[i]);
      h.b.push_back(s.id[static_cast<std::size_t>(partner[uk])]);
      h.xi.push_back(history[uk]);
    }
    for (auto k = wall_offset[i]; k < wall_offset[i + 1]; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (wall_history[uk] == zero) continue;
      h.wall_particle.push_back(s.id[i]);
      h.wall_index.push_back(wall_index[uk]);
      h.wall_xi.push_back(wall_history[uk]);
    }
  }
  return h;
}

void NeighborList::mark_touching(const System& s) {
  touching.assign(partner.size(), 0);
  for (std::size_t k = 0; k < partner.size() && k < owner.size(); ++k) {
    const auto i = static_cast<std::size_t>(owner[k]), j = static_cast<std::size_t>(partner[k]);
    // The force loop's expression, so the flag is bit-for-bit the one it would set.
    const Vec3 d = s.x[i] - s.x[j];
    const double rs = s.radius[i] + s.radius[j];
    touching[k] = dot(d, d) < rs * rs;
  }
}

void NeighborList::forget_separated() {
  if (touching.size() != history.size()) return;
  for (std::size_t k = 0; k < history.size(); ++k)
    if (!touching[k]) history[k] = {};
}

void NeighborList::build_transposed(std::size_t n) {
  owner.resize(partner.size());
  wall_owner.resize(wall_index.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = offset[i]; k < offset[i + 1]; ++k)
      owner[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
    for (auto k = wall_offset[i]; k < wall_offset[i + 1]; ++k)
      wall_owner[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
  }
  t_offset.assign(n + 1, 0);
  for (auto j : partner) ++t_offset[static_cast<std::size_t>(j) + 1];
  for (std::size_t i = 0; i < n; ++i) t_offset[i + 1] += t_offset[i];
  t_slot.resize(partner.size());
  std::vector<std::int32_t> fill(t_offset.begin(), t_offset.end() - 1);
  for (std::size_t k = 0; k < partner.size(); ++k)
    t_slot[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner[k])]++)] =
        static_cast<std::int32_t>(k);
}

std::size_t NeighborList::bytes() const {
  const auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return cap(offset) + cap(partner) + cap(owner) + cap(wall_owner) + cap(history) +
         cap(wall_offset) + cap(wall_index) + cap(wall_history) + cap(t_offset) + cap(t_slot) +
         cap(x_ref) + cap(touching);
}

}  // namespace gd::sim
