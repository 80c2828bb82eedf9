#pragma once
// The traversal every contact law shares (contact_law.hpp says what a law provides): it finds
// the touching pairs of the Verlet list and the touching walls, gathers their inputs into
// batches, evaluates the law on a whole batch at once (vectorized), and adds the forces and
// torques to both particles. The contact point's geometry is the same for every law: n from j
// (or the wall) to i, δ = R_i + R_j − r, R* = R_i R_j/(R_i + R_j), m* = m_i m_j/(m_i + m_j),
// contact arms R − δ/2 (walls: R* = R_i, m* = m_i), and torque −cr (n × F_t) on each.
//
// Threads work on contiguous chunks of particles; every particle's contributions are summed in
// the same order for any thread count — its pairs as partner (ascending slot), then as owner,
// then its walls — so forces, and the whole trajectory, are bit-identical for any thread count
// (contact_traversal.cpp).
//
// The laws a scenario can pick (contact.model, contact.tangential; dem_factory.hpp):
#include <cstdint>
#include <vector>

#include "sim/dem/contact_law.hpp"
#include "sim/dem/contact_model.hpp"
#include "sim/dem/normal_hertz.hpp"
#include "sim/dem/normal_hooke.hpp"
#include "sim/dem/tangential_history.hpp"
#include "sim/dem/tangential_no_history.hpp"

namespace gd::sim {

struct ContactBatch;  // the vectorized kernel's lanes (contact_traversal.cpp)

template <class Law>
class ContactTraversal final : public ContactModel {
 public:
  // `reset_on_separation`: a pair apart loses its history at once (contact.history_reset =
  // "separation"); otherwise it keeps it until the next rebuild, as LIGGGHTS does.
  explicit ContactTraversal(bool reset_on_separation = true, LawParameters parameters = {});
  ~ContactTraversal() override;
  void compute(System& s, NeighborList& nl, const WallSet& walls, const Materials& materials,
               double dt, ContactStats* stats, int threads = 1) override;
  ElasticEnergy elastic_energy(const System& s, const NeighborList& nl, const WallSet& walls,
                               const Materials& materials) const override;
  std::size_t bytes() const override;

 private:
  using Coefficients = typename Law::Coefficients;
  template <bool kStats>
  void compute_chunked(System& s, NeighborList& nl, const WallSet& walls, double dt,
                       ContactStats* stats, int threads, int ntypes, int wall_type);
  void cross_pairs(System& s, NeighborList& nl, double dt, std::size_t th, std::size_t nth,
                   int ntypes);
  template <bool kStats>
  void chunk(System& s, NeighborList& nl, const WallSet& walls, double dt, ContactStats* stats,
             std::size_t th, std::size_t nth, int ntypes, int wall_type);
  void fill_table(const Materials& m, std::vector<Coefficients>& table) const;
  // A pair whose partner lies in a later thread's chunk, computed before the chunks run.
  struct CrossResult {
    Vec3 f, ti, tj;  // force on the owner, cr_i (n × F_t), cr_j (n × F_t)
    double fn = 0;
    std::uint8_t touch = 0;
  };
  bool reset_on_separation_ = true;
  LawParameters parameters_;
  std::vector<Coefficients> table_;                     // per type pair, from the Materials
  std::vector<ContactBatch> batches_;                   // one per thread
  std::vector<std::vector<std::int32_t>> cross_slots_;  // per thread, ascending
  std::vector<std::vector<CrossResult>> cross_results_;
};

// LIGGGHTS `gran model hertz tangential history` (the default, "hertz_mindlin"), `... hertz
// tangential no_history`, `... hooke tangential history`, `... hooke tangential no_history`.
using HertzMindlinHistory = ContactTraversal<ContactLaw<NormalHertz, TangentialHistory>>;
using HertzNoHistory = ContactTraversal<ContactLaw<NormalHertz, TangentialNoHistory>>;
using HookeHistory = ContactTraversal<ContactLaw<NormalHooke, TangentialHistory>>;
using HookeNoHistory = ContactTraversal<ContactLaw<NormalHooke, TangentialNoHistory>>;
extern template class ContactTraversal<ContactLaw<NormalHertz, TangentialHistory>>;
extern template class ContactTraversal<ContactLaw<NormalHertz, TangentialNoHistory>>;
extern template class ContactTraversal<ContactLaw<NormalHooke, TangentialHistory>>;
extern template class ContactTraversal<ContactLaw<NormalHooke, TangentialNoHistory>>;

}  // namespace gd::sim
