#pragma once
// Jittered simple-cubic lattices: the loose start of a pour (packing.hpp) and LIGGGHTS'
// `lattice sc` + `displace_atoms random` of the thin-bed benchmark.
#include <cstdint>
#include <vector>

#include "sim/dem/vec3.hpp"
#include "sim/scene/random.hpp"

namespace gd::sim {

struct LatticeSpec {
  Vec3 lo, hi;                  // region the unjittered points lie in (inclusive)
  double spacing = 0;           // [m]
  double jitter = 0;            // each coordinate moves by uniform(−jitter, +jitter) [m]
  bool origin_aligned = false;  // points at integer multiples of spacing (LIGGGHTS), else
                                // starting at lo
};

// Points ordered x fastest, then z, then y (bottom layer first).
std::vector<Vec3> jittered_lattice(const LatticeSpec& spec, Random& rng);

}  // namespace gd::sim
