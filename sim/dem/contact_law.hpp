#pragma once
// A contact law F_c,i of eq. (1) as LIGGGHTS composes one (its ContactModel<normal, tangential>):
// a normal sub-model turns the overlap into F_n and hands the tangential sub-model its stiffness
// k_t and damping γ_t; the tangential sub-model turns the slip velocity (and, where it keeps
// one, its history ξ) into F_t. The traversal (contact_traversal.hpp) does the rest for every
// law alike: finds the touching pairs, gathers their inputs, adds F = F_n n + F_t and the
// torques to both particles in a fixed order. A sub-model is a small struct:
//   Normal:     Coefficients (per type pair), coefficients(PairCoefficients, LawParameters),
//               terms(c, δ, R*, m*, v_n) -> NormalTerms, elastic_energy(c, δ, R*, m*)
//   Tangential: kHistorySlots (doubles of history per contact: 3 for ξ, 0 for none),
//               force(terms, μ, dt, n, v_t, ξ) -> F_t, elastic_energy(k_t, ξ)
// Laws (docs/architecture.md, Simulator physics): normal_hertz.hpp, normal_hooke.hpp,
// tangential_history.hpp, tangential_no_history.hpp.
#include <cstddef>

#include "sim/dem/materials.hpp"

namespace gd::sim {

// Scenario settings of the laws that need them (contact.characteristic_velocity,
// contact.tangential_damping).
struct LawParameters {
  double characteristic_velocity = 0;  // Hooke's k_n scale [m/s] (LIGGGHTS characteristicVelocity)
  bool tangential_damping = true;  // Hooke: γ_t = γ_n (true) or 0 (LIGGGHTS tangential_damping)
};

// What the normal sub-model hands on: F_n (signed, along n from j to i), k_t and γ_t.
struct NormalTerms {
  double fn = 0, kt = 0, gt = 0;
};

template <class NormalModel, class TangentialModel>
struct ContactLaw {
  using Normal = NormalModel;
  using Tangential = TangentialModel;
  static constexpr std::size_t kHistorySlots = Tangential::kHistorySlots;
  struct Coefficients {
    typename Normal::Coefficients normal;
    double mu = 0;
  };
  static Coefficients coefficients(const PairCoefficients& p, const LawParameters& q) {
    return {Normal::coefficients(p, q), p.mu};
  }
};

}  // namespace gd::sim
