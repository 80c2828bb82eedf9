#pragma once
// HDF5 layout of particle states, shared by packings, checkpoints and run files:
//   <group>/x, v, omega, f, torque, f_fluid  (N, 3) float64 [m, m/s, rad/s, N, N m, N]
//   <group>/radius (N) float64 [m], type (N) int32, id (N) int32
//   <group>/history/{a, b, xi, wall_particle, wall_index, wall_xi}  contact history by id
// Arrays are stored in the order given (internal, cell-sorted order for checkpoints so a
// resumed run is bit-identical; id order for packings).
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

// The Verlet list exactly as it is (CSR, histories, reference positions).
void write_neighbors(H5Writer& w, const std::string& group, const NeighborList& nl);
NeighborList read_neighbors(const H5Reader& r, const std::string& group, std::size_t n,
                            const std::string& where);

// System in id order (packings and "file" inputs need no internal order).
System sorted_by_id(const System& s);

}  // namespace gd::sim
