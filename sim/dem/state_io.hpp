#pragma once
// HDF5 layout of particle states, shared by packings, checkpoints and run files:
//   <group>/x, v, omega, f, torque, f_fluid  (N, 3) float64 [m, m/s, rad/s, N, N m, N]
//   <group>/radius (N) float64 [m], type (N) int32, id (N) int32
//   <group>/history/{a, b, xi, wall_particle, wall_index, wall_xi}  contact history by id
// Arrays are stored in the order given (id order for checkpoints and packings; a checkpoint
// adds state/x_ref, the positions at the last neighbour-list build, from which a resumed run
// rebuilds the same list on any number of ranks).
#include <string>

#include "core/h5_file.hpp"
#include "sim/dem/contact_history.hpp"
#include "sim/dem/materials.hpp"
#include "sim/dem/neighbor_list.hpp"
#include "sim/dem/system.hpp"

namespace gd::sim {

// `dynamics`: also f, torque, f_fluid (checkpoints need them; packings are at rest).
void write_system(H5Writer& w, const std::string& group, const System& s, bool dynamics);
// Masses and inertias are re-derived from radius and the type densities (so they are
// bit-identical to the original run's). `where` names the file in errors.
System read_system(const H5Reader& r, const std::string& group, const Materials& m,
                   const std::string& where);

void write_history(H5Writer& w, const std::string& group, const ContactHistory& h);
ContactHistory read_history(const H5Reader& r, const std::string& group);

// Per-particle (N, 3) arrays, as write_system stores them (checkpoints' state/x_ref).
void write_positions(H5Writer& w, const std::string& name, const std::vector<Vec3>& x);
std::vector<Vec3> read_positions(const H5Reader& r, const std::string& name, std::size_t n,
                                 const std::string& where);

// System in id order (packings and "file" inputs need no internal order).
System sorted_by_id(const System& s);

}  // namespace gd::sim
