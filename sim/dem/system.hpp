#pragma once
// The particles: one struct of arrays (ExaMiniMD's `System`), every per-particle quantity in
// its own contiguous array, all in the same (cell-sorted) order. The neighbor search permutes
// them together; `id` keeps each particle's identity (dense, 0..N-1) across those sorts.
#include <cstdint>
#include <vector>

#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct System {
  std::vector<Vec3> x;              // position [m], box frame
  std::vector<Vec3> v;              // velocity [m/s]
  std::vector<Vec3> omega;          // angular velocity [rad/s]
  std::vector<Vec3> f;              // total force [N] (contacts + body + fluid)
  std::vector<Vec3> torque;         // [N m]
  std::vector<Vec3> f_fluid;        // fluid-particle force F_fp (eq. 1) set by the gas coupling [N]
  std::vector<double> radius;       // [m]
  std::vector<double> mass;         // [kg]
  std::vector<double> inv_mass;     // 1/m; 0 freezes the particle (packing preparation)
  std::vector<double> inv_inertia;  // 1/I, I = 2/5 m r² (solid sphere); 0 when frozen
  std::vector<std::int32_t> type;
  std::vector<std::int32_t> id;
  // What the gas coupling froze for the particle at the last coupling (sim/gas/vans_gas.hpp):
  // its drag coefficient K_p = V_p β [kg/s], the gas velocity u_f at its cell [m/s] and the
  // explicit force −V_p ∇p + V_p ∇·τ [N]. Here, not in the gas, so that they travel with the
  // particle through every sort and migration and each rank holds only its own.
  std::vector<double> drag_coefficient;
  std::vector<Vec3> fluid_velocity;
  std::vector<Vec3> explicit_force;
  // false: f_fluid and the three frozen terms are not held (a run without gas; 80 B per
  // particle saved). Every member keeps them empty then; particle() reads them as zero.
  bool fluid_terms = true;
  // Domain decomposition (sim/dem/decomposition.hpp): for a ghost, a copy of a particle another
  // rank owns, that rank; -1 for a particle owned here. Empty: all owned (one rank).
  std::vector<std::int32_t> ghost_rank;

  // One particle's every field, for the exchanges between ranks.
  struct Particle {
    Vec3 x, v, omega, f, torque, f_fluid;
    double radius, mass, inv_mass, inv_inertia;
    std::int32_t type, id;
    double drag_coefficient;
    Vec3 fluid_velocity, explicit_force;
  };

  std::size_t size() const { return x.size(); }
  bool ghost(std::size_t i) const { return i < ghost_rank.size() && ghost_rank[i] >= 0; }
  Particle particle(std::size_t i) const;
  // Appends p as owned (ghost_from < 0) or as a ghost of rank ghost_from.
  void push(const Particle& p, std::int32_t ghost_from = -1);
  // Keeps only particles with keep[i] != 0, ids unchanged.
  void keep_only(const std::vector<char>& keep);
  void reserve(std::size_t n);
  // Appends an at-rest particle of the given density; its id is its index.
  void add(Vec3 pos, double r, double density, std::int32_t type_index);
  // Reorders every array: new index k takes old index order[k].
  void permute(const std::vector<std::int32_t>& order);
  // Keeps only particles with keep[i] != 0 and renumbers ids densely in the current order.
  void remove_if_not(const std::vector<char>& keep);
  // Frozen particles keep their mass for the contact law but are not moved by the integrator.
  void freeze(std::size_t i);
  void unfreeze_all();
  // Re-derives mass, inverse mass and inertia from radius and the per-type density.
  void set_mass_from_density(std::size_t i, double density);
  // Frees the fluid terms (fluid_terms = false), or holds them again, as zeros.
  void drop_fluid_terms();
  void hold_fluid_terms();
};

}  // namespace gd::sim
