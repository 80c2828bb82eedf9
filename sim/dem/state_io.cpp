#include "sim/dem/state_io.hpp"

#include <numeric>

#include "core/error.hpp"

namespace gd::sim {

namespace {

void write_vec3(H5Writer& w, const std::string& name, const std::vector<Vec3>& v,
                const std::string& units) {
  const auto f = flat(v);
  w.write<double>(name, f, {v.size(), 3}, units);
}

std::vector<Vec3> read_vec3(const H5Reader& r, const std::string& name, std::size_t n,
                            const std::string& where) {
  const auto f = r.read<double>(name);
  if (f.size() != 3 * n)
    throw Error(where + ": " + name, "expected " + std::to_string(n) + " x 3 values");
  std::vector<Vec3> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
  return v;
}

}  // namespace

void write_system(H5Writer& w, const std::string& g, const System& s, bool dynamics) {
  write_vec3(w, g + "/x", s.x, "m");
  write_vec3(w, g + "/v", s.v, "m/s");
  write_vec3(w, g + "/omega", s.omega, "rad/s");
  if (dynamics) {
    write_vec3(w, g + "/f", s.f, "N");
    write_vec3(w, g + "/torque", s.torque, "N m");
    write_vec3(w, g + "/f_fluid", s.f_fluid, "N");
    // Frozen particles only exist while a packing is prepared, never in a checkpoint.
  }
  w.write(g + "/radius", s.radius, "m");
  w.write(g + "/type", s.type, "1");
  w.write(g + "/id", s.id, "1");
}

System read_system(const H5Reader& r, const std::string& g, const Materials& m,
                   const std::string& where) {
  System s;
  s.radius = r.read<double>(g + "/radius");
  const std::size_t n = s.radius.size();
  s.type = r.read<std::int32_t>(g + "/type");
  s.id = r.read<std::int32_t>(g + "/id");
  if (s.type.size() != n || s.id.size() != n)
    throw Error(where + ": " + g, "radius, type and id differ in length");
  s.x = read_vec3(r, g + "/x", n, where);
  s.v = r.has(g + "/v") ? read_vec3(r, g + "/v", n, where) : std::vector<Vec3>(n);
  s.omega = r.has(g + "/omega") ? read_vec3(r, g + "/omega", n, where) : std::vector<Vec3>(n);
  s.f = r.has(g + "/f") ? read_vec3(r, g + "/f", n, where) : std::vector<Vec3>(n);
  s.torque = r.has(g + "/torque") ? read_vec3(r, g + "/torque", n, where) : std::vector<Vec3>(n);
  s.f_fluid = r.has(g + "/f_fluid") ? read_vec3(r, g + "/f_fluid", n, where) : std::vector<Vec3>(n);
  // The gas's frozen terms are the gas's datasets (VansGas::load fills them).
  s.drag_coefficient.assign(n, 0.0);
  s.fluid_velocity.assign(n, Vec3{});
  s.explicit_force.assign(n, Vec3{});
  s.mass.resize(n);
  s.inv_mass.resize(n);
  s.inv_inertia.resize(n);
  std::vector<char> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.type[i] < 0 || s.type[i] >= m.count())
      throw Error(where + ": " + g + "/type",
                  "particle type " + std::to_string(s.type[i]) + " is not in the scenario");
    if (!(s.radius[i] > 0)) throw Error(where + ": " + g + "/radius", "radius must be > 0");
    const auto id = s.id[i];
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)])
      throw Error(where + ": " + g + "/id", "ids must be 0..N-1, each once");
    seen[static_cast<std::size_t>(id)] = 1;
    s.set_mass_from_density(i, m.type(s.type[i]).density);
  }
  return s;
}

void write_history(H5Writer& w, const std::string& g, const ContactHistory& h) {
  w.write(g + "/a", h.a, "1");
  w.write(g + "/b", h.b, "1");
  write_vec3(w, g + "/xi", h.xi, "m");
  w.write(g + "/wall_particle", h.wall_particle, "1");
  w.write(g + "/wall_index", h.wall_index, "1");
  write_vec3(w, g + "/wall_xi", h.wall_xi, "m");
}

ContactHistory read_history(const H5Reader& r, const std::string& g) {
  ContactHistory h;
  if (!r.has(g + "/a")) return h;
  h.a = r.read<std::int32_t>(g + "/a");
  h.b = r.read<std::int32_t>(g + "/b");
  h.xi = read_vec3(r, g + "/xi", h.a.size(), g);
  h.wall_particle = r.read<std::int32_t>(g + "/wall_particle");
  h.wall_index = r.read<std::int32_t>(g + "/wall_index");
  h.wall_xi = read_vec3(r, g + "/wall_xi", h.wall_particle.size(), g);
  return h;
}

void write_positions(H5Writer& w, const std::string& name, const std::vector<Vec3>& x) {
  write_vec3(w, name, x, "m");
}

std::vector<Vec3> read_positions(const H5Reader& r, const std::string& name, std::size_t n,
                                 const std::string& where) {
  return read_vec3(r, name, n, where);
}

System sorted_by_id(const System& s) {
  std::vector<std::int32_t> order(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    order[static_cast<std::size_t>(s.id[i])] = static_cast<std::int32_t>(i);
  System out = s;
  out.permute(order);
  return out;
}

}  // namespace gd::sim
