#pragma once
// Hertz–Mindlin with tangential history, exactly as LIGGGHTS `gran model hertz tangential
// history` (DESIGN.md, Simulator physics; normal_model_hertz.h, tangential_model_history.h):
//   δ = R_i+R_j−r, a = √(R*δ), k_n = 4/3 E*a, k_t = 8G*a, γ = −2√(5/6)β√(S m*),
//   F_n = k_n δ − γ_n v_n (no force limiting, as LIGGGHTS' default),
//   ξ += v_t dt, ξ −= (ξ·n)n, F_t = −k_t ξ, Coulomb cap μ|F_n| with ξ = −F_t/k_t (no damping
//   while sliding), else F_t −= γ_t v_t; contact arms R − δ/2.
//
// Loop structure: a branch-free pass finds the touching pairs of the Verlet list (about half
// of them), then a straight-line loop evaluates the law on those. One thread adds each pair's
// force to both particles as it goes; several threads store each pair's force and torques and
// then gather them per particle. Both sum every particle's contributions in the same order —
// its pairs as partner (ascending slot), then as owner, then its walls — so forces, and the
// whole trajectory, are bit-identical for any thread count.
#include <cstdint>
#include <vector>

#include "sim/dem/contact_model.hpp"

namespace gd::sim {

struct ContactBatch;  // the vectorized kernel's lanes (hertz_mindlin.cpp)

class HertzMindlinHistory : public ContactModel {
 public:
  HertzMindlinHistory();
  ~HertzMindlinHistory() override;
  void compute(System& s, NeighborList& nl, const WallSet& walls, const Materials& materials,
               double dt, ContactStats* stats, int threads = 1) override;
  std::size_t bytes() const;

 private:
  template <bool kStats>
  void compute_serial(System& s, NeighborList& nl, const WallSet& walls, const Materials& m,
                      double dt, ContactStats* stats);
  template <bool kStats>
  void compute_threaded(System& s, NeighborList& nl, const WallSet& walls, const Materials& m,
                        double dt, ContactStats* stats, int threads);
  std::vector<std::int32_t> list_;     // touching slots of this step
  std::vector<ContactBatch> batches_;  // one per thread
  // Threaded path: each slot's force on the owner and its two torque terms cr·(n × F_t), and
  // likewise per wall slot.
  std::vector<Vec3> pair_f_, pair_ti_, pair_tj_, wall_f_, wall_t_;
};

}  // namespace gd::sim
