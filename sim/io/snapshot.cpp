#include "sim/io/snapshot.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

namespace {

template <class T>
void write_vec3(H5Writer& w, const std::string& name, const std::vector<Vec3>& v,
                const std::vector<std::int32_t>& id, const std::string& units) {
  std::vector<T> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto r = 3 * static_cast<std::size_t>(id[i]);
    out[r] = static_cast<T>(v[i].x);
    out[r + 1] = static_cast<T>(v[i].y);
    out[r + 2] = static_cast<T>(v[i].z);
  }
  w.write<T>(name, out, {v.size(), 3}, units);
}

template <class T>
void write_scalar(H5Writer& w, const std::string& name, const std::vector<double>& v,
                  const std::vector<std::int32_t>& id, const std::string& units) {
  std::vector<T> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[static_cast<std::size_t>(id[i])] = static_cast<T>(v[i]);
  w.write<T>(name, out, {v.size()}, units);
}

template <class T>
void write_all(H5Writer& w, const std::string& g, const GatheredState& gs,
               const SnapshotOptions& opt) {
  const System& s = gs.system;
  write_vec3<T>(w, g + "/x", s.x, s.id, "m");
  write_vec3<T>(w, g + "/v", s.v, s.id, "m/s");
  write_vec3<T>(w, g + "/omega", s.omega, s.id, "rad/s");
  std::vector<std::int32_t> coord(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    coord[static_cast<std::size_t>(s.id[i])] = gs.coordination[i];
  w.write(g + "/coordination", coord, "1");
  write_scalar<T>(w, g + "/fn", gs.fn_sum, s.id, "N");
  if (!opt.contacts) return;
  std::vector<T> fn(gs.contact_fn.begin(), gs.contact_fn.end());
  w.write<std::int32_t>(g + "/contacts/pairs", gs.contact_pairs, {fn.size(), 2}, "1");
  w.write<T>(g + "/contacts/fn", fn, {fn.size()}, "N");
}

}  // namespace

std::string snapshot_group(long index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "snapshots/%06ld", index);
  return buf;
}

void write_particle_constants(H5Writer& w, const Simulation& sim, const GatheredState& gs) {
  const System& s = gs.system;
  std::vector<double> r(s.size()), m(s.size());
  std::vector<std::int32_t> t(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto k = static_cast<std::size_t>(s.id[i]);
    r[k] = s.radius[i];
    m[k] = s.mass[i];
    t[k] = s.type[i];
  }
  w.write(kParticleRadius, r, "m");
  w.write(kParticleMass, m, "kg");
  w.write(kParticleType, t, "1");
  // The types behind particles/type, indexed by it (the scenario's [types.NAME] tables).
  std::vector<double> diameter, density;
  std::string names;
  for (const ParticleType& ty : sim.materials().types()) {
    diameter.push_back(ty.diameter);
    density.push_back(ty.density);
    names += (names.empty() ? "" : ",") + ty.name;
  }
  w.write(kTypeDiameter, diameter, "m");
  w.write(kTypeDensity, density, "kg/m^3");
  w.attribute(kParticleType, kAttrTypeNames, names);
}

void write_snapshot(H5Writer& w, long index, const Simulation& sim, const GatheredState& gs,
                    const SnapshotOptions& opt) {
  const std::string g = snapshot_group(index);
  if (opt.double_precision)
    write_all<double>(w, g, gs, opt);
  else
    write_all<float>(w, g, gs, opt);
  sim.gas().write_snapshot(w, g + "/gas", gs.system, opt.double_precision);
  const double t = sim.time();
  w.attribute(g, "time", t);
  w.attribute(g, "step", static_cast<double>(sim.step_count()));
  w.attribute(g, "container_displacement", sim.settings().vibration.displacement(t));
  w.attribute(g, "container_velocity", sim.settings().vibration.velocity(t));
}

RunReader::RunReader(const std::filesystem::path& path) : r_(path) {
  if (!r_.has(kSnapshotTimes))
    throw Error(path.string(), "not a granudrop run file (no /snapshots/time)");
  time_ = r_.read<double>(kSnapshotTimes);
  const auto st = r_.read<std::int64_t>(kSnapshotSteps);
  step_.assign(st.begin(), st.end());
  radius_ = r_.read<double>(kParticleRadius);
  type_ = r_.read<std::int32_t>(kParticleType);
  // Run files written before the types table carry radius and type only.
  if (r_.has(kTypeDensity)) {
    const auto names = r_.string_attribute(kParticleType, kAttrTypeNames);
    const auto d = r_.read<double>(kTypeDiameter);
    const auto rho = r_.read<double>(kTypeDensity);
    std::size_t from = 0;
    for (std::size_t k = 0; k < rho.size(); ++k) {
      const auto to = std::min(names.find(',', from), names.size());
      types_.push_back({names.substr(from, to - from), d[k], rho[k]});
      from = to + 1;
    }
  }
}

std::vector<double> RunReader::array(std::size_t k, const std::string& name) const {
  return r_.read<double>(snapshot_group(static_cast<long>(k)) + "/" + name);
}

std::vector<std::int32_t> RunReader::coordination(std::size_t k) const {
  return r_.read<std::int32_t>(snapshot_group(static_cast<long>(k)) + "/coordination");
}

std::string RunReader::scenario() const {
  return r_.string_attribute("/", "scenario");
}

std::vector<std::string> RunReader::scenario_overrides() const {
  return split_overrides(r_.string_attribute("/", "scenario_overrides"));
}

}  // namespace gd::sim
