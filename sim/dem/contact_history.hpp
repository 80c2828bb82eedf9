#pragma once
// Tangential contact history ξ keyed by particle ids, so it survives neighbor-list rebuilds,
// particle re-sorting, checkpoints and cached packings (LIGGGHTS keeps it per contact pair).
// A pair's ξ is stored once, oriented for the normal n pointing from `b` to `a`; seen from the
// other side it is −ξ.
#include <cstdint>
#include <vector>

#include "sim/dem/vec3.hpp"

namespace gd::sim {

// One entry as a flat record, for sending between ranks and gathering (a particle–wall entry
// carries the wall's index in `b`).
struct HistoryRecord {
  std::int32_t a, b;
  Vec3 xi;
};

struct ContactHistory {
  std::vector<std::int32_t> a, b;  // particle ids
  std::vector<Vec3> xi;
  std::vector<std::int32_t> wall_particle, wall_index;  // particle id, wall index
  std::vector<Vec3> wall_xi;

  std::size_t pair_count() const { return a.size(); }
  std::size_t wall_count() const { return wall_particle.size(); }
  bool empty() const { return a.empty() && wall_particle.empty(); }

  // The entries whose particles all have a new id (new_id[old] >= 0), keyed by it; the others go
  // to `rest` (when given) with their old ids.
  ContactHistory remapped(const std::vector<std::int32_t>& new_id,
                          ContactHistory* rest = nullptr) const;
  void append(const ContactHistory& other);
  // Forgets the contacts with walls of index >= n.
  void keep_walls_below(std::int32_t n);
};

// Constant-time-ish lookup of a ContactHistory: per id, its contacts (a few at most).
class HistoryLookup {
 public:
  HistoryLookup(const ContactHistory& h, std::size_t id_count);
  // ξ of the pair (a, b) oriented for n from b to a; zero when the pair has no history.
  Vec3 pair(std::int32_t a, std::int32_t b) const;
  Vec3 wall(std::int32_t particle, std::int32_t wall) const;

 private:
  std::vector<std::int32_t> offset_, partner_, w_offset_, w_index_;
  std::vector<Vec3> xi_, w_xi_;
};

}  // namespace gd::sim
