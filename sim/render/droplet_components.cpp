#include "sim/render/droplet_components.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace gd::sim::render {

namespace {

struct DisjointSets {
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smallest index as root: deterministic
  }
  std::vector<std::size_t> parent;
};

std::int64_t cell_key(std::int64_t i, std::int64_t j, std::int64_t k) {
  // 21 bits a coordinate: a box of 2^21 cells of ≥ 1 mm is 2 km.
  constexpr std::int64_t m = (std::int64_t{1} << 21) - 1;
  return ((i & m) << 42) | ((j & m) << 21) | (k & m);
}

}  // namespace

DropletComponents droplet_components(std::span<const double> xyz, std::span<const double> radius,
                                     std::span<const std::int32_t> ids,
                                     const ComponentSettings& s) {
  DropletComponents out;
  const std::size_t n = ids.size();
  out.beads = static_cast<int>(n);
  out.label.assign(n, -1);
  if (n == 0) return out;
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0;
  for (const auto id : ids) {
    rmin = std::min(rmin, radius[static_cast<std::size_t>(id)]);
    rmax = std::max(rmax, radius[static_cast<std::size_t>(id)]);
  }
  const double gap = s.gap_fraction * 2.0 * rmin;
  const double cell = 2.0 * rmax + gap;  // any joined pair lies in neighbouring cells
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  std::vector<std::array<std::int64_t, 3>> at(n);
  for (std::size_t a = 0; a < n; ++a) {
    const auto p = 3 * static_cast<std::size_t>(ids[a]);
    for (int d = 0; d < 3; ++d)
      at[a][static_cast<std::size_t>(d)] =
          static_cast<std::int64_t>(std::floor(xyz[p + static_cast<std::size_t>(d)] / cell));
    cells[cell_key(at[a][0], at[a][1], at[a][2])].push_back(a);
  }
  DisjointSets sets(n);
  for (std::size_t a = 0; a < n; ++a) {
    const auto pa = 3 * static_cast<std::size_t>(ids[a]);
    const double ra = radius[static_cast<std::size_t>(ids[a])];
    for (std::int64_t di = -1; di <= 1; ++di)
      for (std::int64_t dj = -1; dj <= 1; ++dj)
        for (std::int64_t dk = -1; dk <= 1; ++dk) {
          const auto it = cells.find(cell_key(at[a][0] + di, at[a][1] + dj, at[a][2] + dk));
          if (it == cells.end()) continue;
          for (const std::size_t b : it->second) {
            if (b <= a) continue;
            const auto pb = 3 * static_cast<std::size_t>(ids[b]);
            const double reach = ra + radius[static_cast<std::size_t>(ids[b])] + gap;
            double d2 = 0;
            for (std::size_t d = 0; d < 3; ++d) {
              const double dx = xyz[pa + d] - xyz[pb + d];
              d2 += dx * dx;
            }
            if (d2 <= reach * reach) sets.join(a, b);
          }
        }
  }
  // Components by falling size (ties: by smallest member), then labels.
  std::unordered_map<std::size_t, std::size_t> size_of;
  for (std::size_t a = 0; a < n; ++a) ++size_of[sets.find(a)];
  std::vector<std::pair<std::size_t, std::size_t>> comps(size_of.begin(), size_of.end());
  std::sort(comps.begin(), comps.end(), [](const auto& x, const auto& y) {
    return x.second != y.second ? x.second > y.second : x.first < y.first;
  });
  std::unordered_map<std::size_t, std::int32_t> rank;
  for (std::size_t c = 0; c < comps.size(); ++c)
    rank[comps[c].first] = static_cast<std::int32_t>(c);
  for (std::size_t a = 0; a < n; ++a) out.label[a] = rank[sets.find(a)];
  const double total = static_cast<double>(n);
  out.largest = static_cast<double>(comps[0].second) / total;
  out.second = comps.size() > 1 ? static_cast<double>(comps[1].second) / total : 0.0;
  for (const auto& c : comps)
    if (static_cast<double>(c.second) >= s.min_fraction * total) ++out.daughters;
  return out;
}

double detachment_time(std::span<const double> times, std::span<const int> daughters,
                       double persist_s) {
  const std::size_t f = std::min(times.size(), daughters.size());
  for (std::size_t i = 0; i < f; ++i) {
    if (daughters[i] < 2) continue;
    // Confirmed only when the record reaches persist_s past it with every frame split.
    if (times[f - 1] < times[i] + persist_s) break;
    std::size_t j = i;
    while (j < f && times[j] <= times[i] + persist_s && daughters[j] >= 2) ++j;
    if (j == f || times[j] > times[i] + persist_s) return times[i];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace gd::sim::render
