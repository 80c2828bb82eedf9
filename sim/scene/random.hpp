#pragma once
// The simulator's random numbers: a fixed generator and our own uniform mapping, so a seed
// gives the same packing with any standard library.
#include <cstdint>
#include <random>

namespace gd::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed) : gen_(seed) {}
  // Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 gen_;
};

}  // namespace gd::sim
