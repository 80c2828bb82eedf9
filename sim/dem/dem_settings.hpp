#pragma once
// The DEM's settings of a run, from the scenario (sim/scene/scenario.hpp): step, gravity,
// vibration, box, skin, and the names of the modules the factories pick (dem_factory.hpp).
#include <string>

#include "sim/dem/contact_law.hpp"
#include "sim/dem/vec3.hpp"
#include "sim/dem/vibration.hpp"
#include "sim/dem/walls.hpp"

namespace gd::sim {

// When a separated pair loses its tangential history (docs/contact-history.md).
enum class HistoryReset {
  Separation,  // at once (default)
  Rebuild      // at the next neighbour-list rebuild, as LIGGGHTS
};

struct DemSettings {
  double dt = 1e-5;           // [s]
  Vec3 gravity{0, -9.81, 0};  // lab gravity [m/s²], y up
  Vibration vibration;        // of the container
  Box box;                    // the container (what a gas grid covers)
  double skin = 0.34e-3;      // Verlet skin [m]
  HistoryReset history_reset = HistoryReset::Separation;
  // The modules (sim/dem/dem_factory.hpp): scenario keys contact.model, contact.tangential,
  // neighbor.search; the laws' settings contact.characteristic_velocity and
  // contact.tangential_damping.
  std::string contact_model = "hertz_mindlin";
  std::string tangential_model = "history";
  LawParameters law;
  std::string neighbor_search = "cell_verlet";
  // Threads are used only with at least this many particles each (smaller systems run faster
  // on one); results are the same either way.
  long min_particles_per_thread = 2000;
};

}  // namespace gd::sim
