#pragma once
// The Verlet list: a half list (each pair once, owner index < partner index) in CSR form with
// each pair's tangential history ξ beside it, the particle–wall candidates likewise, and the
// transposed index the threaded force loop uses to gather the partner side of each pair in a
// fixed order (so the sum, and the result, do not depend on the thread count).
#include <cstdint>
#include <vector>

#include "sim/dem/contact_history.hpp"
#include "sim/dem/system.hpp"

namespace gd::sim {

struct NeighborList {
  std::vector<std::int32_t> offset;   // N+1; pairs of owner i are [offset[i], offset[i+1])
  std::vector<std::int32_t> partner;  // j > i
  std::vector<std::int32_t> owner;    // i of each slot
  std::vector<Vec3> history;          // ξ per pair, n from j to i
  std::vector<std::int32_t> wall_offset, wall_index;
  std::vector<std::int32_t> wall_owner;  // particle of each wall slot
  std::vector<Vec3> wall_history;
  // For particle j: the pair slots naming j as partner, ascending.
  std::vector<std::int32_t> t_offset, t_slot;
  std::vector<Vec3> x_ref;  // positions at the last build
  // Per pair slot: 1 when the pair touched at the last force computation (what a rebuild with
  // contact.history_reset = "rebuild" keeps the history of; docs/contact-history.md).
  std::vector<std::uint8_t> touching;
  double skin = 0;
  long builds = 0;

  bool built_for(const System& s) const { return !offset.empty() && offset.size() == s.size() + 1; }
  std::size_t pair_count() const { return partner.size(); }
  // The non-zero histories, keyed by id (for the next build, checkpoints and packings).
  ContactHistory export_history(const System& s) const;
  // Sets `touching` from the positions, as the force loop does (after a restore).
  void mark_touching(const System& s);
  // Zeroes the history of every pair that did not touch at the last force computation.
  void forget_separated();
  // Rebuilds owner and t_offset/t_slot from offset/partner.
  void build_transposed(std::size_t n);
  // Bytes held (for the memory report).
  std::size_t bytes() const;
};

}  // namespace gd::sim
