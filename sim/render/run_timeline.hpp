#pragma once
// Bead positions at any instant between a run's snapshots: cubic Hermite interpolation of each
// bead's container-frame path from the positions and velocities of the two snapshots around the
// instant (linear where a snapshot has no velocities), so motion blur integrates real motion
// between snapshots rather than smearing one snapshot.
#include <span>
#include <vector>

#include "sim/io/snapshot.hpp"

namespace gd::sim::render {

class RunTimeline {
 public:
  explicit RunTimeline(const RunReader& run);
  double t_first() const;
  double t_last() const;
  // Positions (3N, id order, container frame) at t; beads whose interpolated z exceeds z_max
  // get NaN (they are not rendered, and interpolating x and y for them would be wasted).
  void positions(double t, double z_max, std::vector<double>& out);
  // Largest bead speed [m/s] in the two snapshots around t (for choosing blur sub-steps).
  double max_speed(double t);

 private:
  void load(double t);
  const RunReader& run_;
  std::size_t k0_ = static_cast<std::size_t>(-1);
  std::vector<double> x0_, x1_, v0_, v1_;
  double t0_ = 0, t1_ = 0, vmax_ = 0;
};

}  // namespace gd::sim::render
