#pragma once
// Velocity Verlet for translation and rotation (LIGGGHTS fix nve/sphere): the two half steps
// around the force computation of eq. (1). Frozen particles (inverse mass 0) stay put.
#include "sim/dem/system.hpp"

namespace gd::sim {

class VelocityVerlet {
 public:
  // v += ½dt F/m, x += dt v, ω += ½dt τ/I
  static void initial(System& s, double dt, int threads);
  // v += ½dt F/m, ω += ½dt τ/I
  static void final(System& s, double dt, int threads);
};

}  // namespace gd::sim
