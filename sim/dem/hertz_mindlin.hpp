#pragma once
// Hertz–Mindlin with tangential history, exactly as LIGGGHTS `gran model hertz tangential
// history` (docs/architecture.md, Simulator physics; normal_model_hertz.h,
// tangential_model_history.h):
//   δ = R_i+R_j−r, a = √(R*δ), k_n = 4/3 E*a, k_t = 8G*a, γ = −2√(5/6)β√(S m*),
//   F_n = k_n δ − γ_n v_n (no force limiting, as LIGGGHTS' default),
//   ξ += v_t dt, ξ −= (ξ·n)n, F_t = −k_t ξ, Coulomb cap μ|F_n| with ξ = −F_t/k_t (no damping
//   while sliding), else F_t −= γ_t v_t; contact arms R − δ/2.
//
// Loop structure: a branch-free scan finds the touching pairs of the Verlet list (about half of
// them) and gathers them into batches, the law is evaluated on a whole batch at once
// (vectorized), and the forces are added to both particles. Threads work on contiguous chunks
// of particles; every particle's contributions are summed in the same order for any thread
// count — its pairs as partner (ascending slot), then as owner, then its walls — so forces, and
// the whole trajectory, are bit-identical for any thread count (hertz_mindlin.cpp).
#include <cstdint>
#include <vector>

#include "sim/dem/contact_model.hpp"

namespace gd::sim {

struct ContactBatch;  // the vectorized kernel's lanes (hertz_mindlin.cpp)

class HertzMindlinHistory : public ContactModel {
 public:
  // `reset_on_separation`: a pair apart loses its history at once (contact.history_reset =
  // "separation"); otherwise it keeps it until the next rebuild, as LIGGGHTS does.
  explicit HertzMindlinHistory(bool reset_on_separation = true);
  ~HertzMindlinHistory() override;
  void compute(System& s, NeighborList& nl, const WallSet& walls, const Materials& materials,
               double dt, ContactStats* stats, int threads = 1) override;
  std::size_t bytes() const;

 private:
  template <bool kStats>
  void compute_chunked(System& s, NeighborList& nl, const WallSet& walls, const Materials& m,
                       double dt, ContactStats* stats, int threads);
  void cross_pairs(System& s, NeighborList& nl, const Materials& m, double dt, std::size_t th,
                   std::size_t nth);
  template <bool kStats>
  void chunk(System& s, NeighborList& nl, const WallSet& walls, const Materials& m, double dt,
             ContactStats* stats, std::size_t th, std::size_t nth);
  // A pair whose partner lies in a later thread's chunk, computed before the chunks run.
  struct CrossResult {
    Vec3 f, ti, tj;  // force on the owner, cr_i (n × F_t), cr_j (n × F_t)
    double fn = 0;
    std::uint8_t touch = 0;
  };
  bool reset_on_separation_ = true;
  std::vector<ContactBatch> batches_;                   // one per thread
  std::vector<std::vector<std::int32_t>> cross_slots_;  // per thread, ascending
  std::vector<std::vector<CrossResult>> cross_results_;
};

}  // namespace gd::sim
