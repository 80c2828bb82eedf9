#pragma once
// Energy bookkeeping for diagnostics and the conservation test.
#include "sim/dem/contact_model.hpp"
#include "sim/dem/materials.hpp"
#include "sim/dem/neighbor_list.hpp"
#include "sim/dem/system.hpp"
#include "sim/dem/walls.hpp"

namespace gd::sim {

struct Energy {
  double translational = 0, rotational = 0;
  double normal_elastic = 0;      // the law's normal work (Hertz: (8/15) E* √R* δ^(5/2))
  double tangential_elastic = 0;  // ½ k_t |ξ|² per contact (k_t at the current overlap)
  double gravitational = 0;       // −m g·x
  double total() const {
    return translational + rotational + normal_elastic + tangential_elastic + gravitational;
  }
};

Energy energy(const System& s, const NeighborList& nl, const WallSet& walls, const Materials& m,
              const ContactModel& law, Vec3 gravity);

}  // namespace gd::sim
