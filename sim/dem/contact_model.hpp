#pragma once
// The contact law F_c,i of eq. (1), as an interface: one call per step computes every
// particle–particle and particle–wall contact force and torque. The implementations are
// laws composed from LIGGGHTS' normal and tangential sub-models over one shared traversal
// (contact_law.hpp, contact_traversal.hpp).
#include <cstdint>
#include <vector>

#include "sim/dem/materials.hpp"
#include "sim/dem/neighbor_list.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/walls.hpp"

namespace gd::sim {

// Per-contact and per-particle figures for snapshots, filled only when asked for.
struct ContactStats {
  std::vector<std::int32_t> coordination;  // particle–particle contacts of each particle
  std::vector<double> fn_sum;              // Σ |F_n| over all its contacts, walls included [N]
  std::vector<double> pair_fn;             // F_n per half-list slot, 0 if not touching [N]
  std::vector<std::uint8_t> pair_touch;    // 1 where the slot's pair touches
  std::vector<double> wall_fn;             // F_n per wall slot [N]
};

// Elastic energy stored in the contacts [J] (diagnostics, energy.hpp).
struct ElasticEnergy {
  double normal = 0, tangential = 0;
};

class ContactModel {
 public:
  virtual ~ContactModel() = default;
  // Overwrites s.f and s.torque with the contact forces and torques and advances the
  // tangential histories in `nl` by one step of length dt.
  virtual void compute(System& s, NeighborList& nl, const WallSet& walls,
                       const Materials& materials, double dt, ContactStats* stats,
                       int threads = 1) = 0;
  // The elastic energy of the touching contacts of a list built for `s`.
  virtual ElasticEnergy elastic_energy(const System& s, const NeighborList& nl,
                                       const WallSet& walls, const Materials& materials) const = 0;
  // Memory the law holds beside the list (batches, per-thread scratch).
  virtual std::size_t bytes() const = 0;
};

}  // namespace gd::sim
