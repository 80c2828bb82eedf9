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

void compact_all(System& s, const std::vector<char>& keep) {
  for (auto* a : {&s.x, &s.v, &s.omega, &s.f, &s.torque}) compact(*a, keep);
  for (auto* a : {&s.radius, &s.mass, &s.inv_mass, &s.inv_inertia}) compact(*a, keep);
  if (s.fluid_terms) {
    for (auto* a : {&s.f_fluid, &s.fluid_velocity, &s.explicit_force}) compact(*a, keep);
    compact(s.drag_coefficient, keep);
  }
}

}  // namespace

void System::reserve(std::size_t n) {
  for (auto* a : {&x, &v, &omega, &f, &torque}) a->reserve(n);
  for (auto* a : {&radius, &mass, &inv_mass, &inv_inertia}) a->reserve(n);
  if (fluid_terms) {
    for (auto* a : {&f_fluid, &fluid_velocity, &explicit_force}) a->reserve(n);
    drag_coefficient.reserve(n);
  }
  type.reserve(n);
  id.reserve(n);
}

void System::add(Vec3 pos, double r, double density, std::int32_t type_index) {
  x.push_back(pos);
  v.push_back({});
  omega.push_back({});
  f.push_back({});
  torque.push_back({});
  radius.push_back(r);
  mass.push_back(0);
  inv_mass.push_back(0);
  inv_inertia.push_back(0);
  type.push_back(type_index);
  id.push_back(static_cast<std::int32_t>(id.size()));
  if (fluid_terms) {
    f_fluid.push_back({});
    drag_coefficient.push_back(0);
    fluid_velocity.push_back({});
    explicit_force.push_back({});
  }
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
  for (auto* a : {&x, &v, &omega, &f, &torque}) apply_order(*a, order, t3);
  std::vector<double> t1;
  for (auto* a : {&radius, &mass, &inv_mass, &inv_inertia}) apply_order(*a, order, t1);
  if (fluid_terms) {
    for (auto* a : {&f_fluid, &fluid_velocity, &explicit_force}) apply_order(*a, order, t3);
    apply_order(drag_coefficient, order, t1);
  }
  apply_order(type, order);
  apply_order(id, order);
  if (ghost_rank.size() == order.size()) apply_order(ghost_rank, order);
}

System::Particle System::particle(std::size_t i) const {
  const bool fl = fluid_terms;
  return {x[i],
          v[i],
          omega[i],
          f[i],
          torque[i],
          fl ? f_fluid[i] : Vec3{},
          radius[i],
          mass[i],
          inv_mass[i],
          inv_inertia[i],
          type[i],
          id[i],
          fl ? drag_coefficient[i] : 0.0,
          fl ? fluid_velocity[i] : Vec3{},
          fl ? explicit_force[i] : Vec3{}};
}

void System::push(const Particle& p, std::int32_t ghost_from) {
  if (ghost_rank.size() != size()) ghost_rank.assign(size(), -1);
  x.push_back(p.x);
  v.push_back(p.v);
  omega.push_back(p.omega);
  f.push_back(p.f);
  torque.push_back(p.torque);
  radius.push_back(p.radius);
  mass.push_back(p.mass);
  inv_mass.push_back(p.inv_mass);
  inv_inertia.push_back(p.inv_inertia);
  type.push_back(p.type);
  id.push_back(p.id);
  if (fluid_terms) {
    f_fluid.push_back(p.f_fluid);
    drag_coefficient.push_back(p.drag_coefficient);
    fluid_velocity.push_back(p.fluid_velocity);
    explicit_force.push_back(p.explicit_force);
  }
  ghost_rank.push_back(ghost_from);
}

void System::keep_only(const std::vector<char>& keep) {
  compact_all(*this, keep);
  compact(type, keep);
  compact(id, keep);
  if (ghost_rank.size() == keep.size()) compact(ghost_rank, keep);
}

void System::remove_if_not(const std::vector<char>& keep) {
  compact_all(*this, keep);
  compact(type, keep);
  if (ghost_rank.size() == keep.size()) compact(ghost_rank, keep);
  id.resize(x.size());
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<std::int32_t>(i);
}

void System::drop_fluid_terms() {
  fluid_terms = false;
  // Swapped with empty vectors: `= {}` would keep their capacity.
  std::vector<Vec3>().swap(f_fluid);
  std::vector<double>().swap(drag_coefficient);
  std::vector<Vec3>().swap(fluid_velocity);
  std::vector<Vec3>().swap(explicit_force);
}

void System::hold_fluid_terms() {
  if (fluid_terms) return;
  fluid_terms = true;
  f_fluid.assign(size(), Vec3{});
  drag_coefficient.assign(size(), 0.0);
  fluid_velocity.assign(size(), Vec3{});
  explicit_force.assign(size(), Vec3{});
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
