#include "sim/dem/system.hpp"

#include <numbers>

namespace gd::sim {

namespace {

template <class T>
void apply_order(std::vector<T>& a, const std::vector<std::int32_t>& order, std::vector<T>& tmp) {
  tmp.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = a[static_cast<std::size_t>(order[k])];
  a.swap(tmp);
}

template <class T>
void apply_order(std::vector<T>& a, const std::vector<std::int32_t>& order) {
  std::vector<T> tmp;
  apply_order(a, order, tmp);
}

template <class T>
void compact(std::vector<T>& a, const std::vector<char>& keep) {
  std::size_t o = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (keep[i]) a[o++] = a[i];
  a.resize(o);
}

}  // namespace

void System::reserve(std::size_t n) {
  for (auto* a : {&x, &v, &omega, &f, &torque, &f_fluid, &fluid_velocity, &explicit_force})
    a->reserve(n);
  for (auto* a : {&radius, &mass, &inv_mass, &inv_inertia, &drag_coefficient}) a->reserve(n);
  type.reserve(n);
  id.reserve(n);
}

void System::add(Vec3 pos, double r, double density, std::int32_t type_index) {
  x.push_back(pos);
  v.push_back({});
  omega.push_back({});
  f.push_back({});
  torque.push_back({});
  f_fluid.push_back({});
  radius.push_back(r);
  mass.push_back(0);
  inv_mass.push_back(0);
  inv_inertia.push_back(0);
  type.push_back(type_index);
  id.push_back(static_cast<std::int32_t>(id.size()));
  drag_coefficient.push_back(0);
  fluid_velocity.push_back({});
  explicit_force.push_back({});
  if (!ghost_rank.empty()) ghost_rank.push_back(-1);
  set_mass_from_density(size() - 1, density);
}

void System::set_mass_from_density(std::size_t i, double density) {
  const double r = radius[i];
  mass[i] = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  inv_mass[i] = 1.0 / mass[i];
  inv_inertia[i] = 1.0 / (0.4 * mass[i] * r * r);
}

void System::permute(const std::vector<std::int32_t>& order) {
  std::vector<Vec3> t3;
  for (auto* a : {&x, &v, &omega, &f, &torque, &f_fluid, &fluid_velocity, &explicit_force})
    apply_order(*a, order, t3);
  std::vector<double> t1;
  for (auto* a : {&radius, &mass, &inv_mass, &inv_inertia, &drag_coefficient})
    apply_order(*a, order, t1);
  apply_order(type, order);
  apply_order(id, order);
  if (ghost_rank.size() == order.size()) apply_order(ghost_rank, order);
}

System::Particle System::particle(std::size_t i) const {
  return {x[i],
          v[i],
          omega[i],
          f[i],
          torque[i],
          f_fluid[i],
          radius[i],
          mass[i],
          inv_mass[i],
          inv_inertia[i],
          type[i],
          id[i],
          drag_coefficient[i],
          fluid_velocity[i],
          explicit_force[i]};
}

void System::push(const Particle& p, std::int32_t ghost_from) {
  if (ghost_rank.size() != size()) ghost_rank.assign(size(), -1);
  x.push_back(p.x);
  v.push_back(p.v);
  omega.push_back(p.omega);
  f.push_back(p.f);
  torque.push_back(p.torque);
  f_fluid.push_back(p.f_fluid);
  radius.push_back(p.radius);
  mass.push_back(p.mass);
  inv_mass.push_back(p.inv_mass);
  inv_inertia.push_back(p.inv_inertia);
  type.push_back(p.type);
  id.push_back(p.id);
  drag_coefficient.push_back(p.drag_coefficient);
  fluid_velocity.push_back(p.fluid_velocity);
  explicit_force.push_back(p.explicit_force);
  ghost_rank.push_back(ghost_from);
}

void System::keep_only(const std::vector<char>& keep) {
  for (auto* a : {&x, &v, &omega, &f, &torque, &f_fluid, &fluid_velocity, &explicit_force})
    compact(*a, keep);
  for (auto* a : {&radius, &mass, &inv_mass, &inv_inertia, &drag_coefficient}) compact(*a, keep);
  compact(type, keep);
  compact(id, keep);
  if (ghost_rank.size() == keep.size()) compact(ghost_rank, keep);
}

void System::remove_if_not(const std::vector<char>& keep) {
  for (auto* a : {&x, &v, &omega, &f, &torque, &f_fluid, &fluid_velocity, &explicit_force})
    compact(*a, keep);
  for (auto* a : {&radius, &mass, &inv_mass, &inv_inertia, &drag_coefficient}) compact(*a, keep);
  compact(type, keep);
  if (ghost_rank.size() == keep.size()) compact(ghost_rank, keep);
  id.resize(x.size());
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<std::int32_t>(i);
}

void System::freeze(std::size_t i) {
  inv_mass[i] = 0;
  inv_inertia[i] = 0;
  v[i] = {};
  omega[i] = {};
}

void System::unfreeze_all() {
  for (std::size_t i = 0; i < size(); ++i) {
    inv_mass[i] = 1.0 / mass[i];
    inv_inertia[i] = 1.0 / (0.4 * mass[i] * radius[i] * radius[i]);
  }
}

}  // namespace gd::sim
