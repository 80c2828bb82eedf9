#include "sim/scene/scenario.hpp"
#include "core/table_one.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "core/suggest.hpp"
#include "sim/dem/dem_factory.hpp"
#include "sim/gas/drag_factory.hpp"
#include "sim/gas/gas_factory.hpp"
#include "sim/gas/gas_grid.hpp"
#include "sim/gas/void_fraction.hpp"
#include "sim/scene/toml_reader.hpp"

namespace gd::sim {

namespace {

bool contains(const std::vector<std::string>& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// TABLE I, simulation column: used when the scenario declares no types.
ParticleType from_table(const gd::table_one::Particles& p) {
  return {p.name,          p.diameter_m,  p.density_kg_m3, p.youngs_modulus_pa,
          p.poisson_ratio, p.restitution, p.friction};
}

std::vector<ParticleType> table_one() {
  return {from_table(gd::table_one::kSimulationBulk),
          from_table(gd::table_one::kSimulationDroplet)};
}

// `base` null: a new type, which must give every property (a missing one is named).
ParticleType read_type(TomlReader& r, const std::string& name, const ParticleType* base) {
  const std::string p = "types." + name + ".";
  ParticleType t = base ? *base : ParticleType{};
  t.name = name;
  const auto get = [&](const char* key, double fallback) {
    if (base) return r.number(p + key, fallback);
    if (!r.has(p + key))
      r.fail(p + key, "missing: a new type '" + name +
                          "' gives diameter, density, youngs_modulus, poisson_ratio, "
                          "restitution and friction");
    return r.number(p + key);
  };
  t.diameter = get("diameter", t.diameter);
  t.density = get("density", t.density);
  t.youngs_modulus = get("youngs_modulus", t.youngs_modulus);
  t.poisson_ratio = get("poisson_ratio", t.poisson_ratio);
  t.restitution = get("restitution", t.restitution);
  t.friction = get("friction", t.friction);
  if (!(t.diameter > 0)) r.fail(p + "diameter", "must be > 0 (got " + fmt(t.diameter) + " m)");
  if (!(t.density > 0)) r.fail(p + "density", "must be > 0");
  if (!(t.youngs_modulus > 0)) r.fail(p + "youngs_modulus", "must be > 0");
  if (!(t.poisson_ratio >= 0 && t.poisson_ratio < 0.5))
    r.fail(p + "poisson_ratio", "must be in [0, 0.5)");
  if (!(t.restitution > 0 && t.restitution <= 1)) r.fail(p + "restitution", "must be in (0, 1]");
  if (!(t.friction >= 0)) r.fail(p + "friction", "must be >= 0");
  return t;
}

int type_index(const TomlReader& r, const std::vector<ParticleType>& types, const std::string& key,
               const std::string& name) {
  for (std::size_t i = 0; i < types.size(); ++i)
    if (types[i].name == name) return static_cast<int>(i);
  std::string known;
  for (const auto& t : types) known += (known.empty() ? "" : ", ") + t.name;
  r.fail(key, "no particle type '" + name + "' (types: " + known + ")");
}

// The most steps a run may take: far beyond any run (10^12 steps of the smallest bed take
// years) and far inside int64, so step counts and their products never overflow.
constexpr double kMaxSteps = 1e12;

void check_step_count(const TomlReader& r, const std::string& key, double seconds, double dt) {
  if (!(seconds / dt <= kMaxSteps))
    r.fail(key, fmt(seconds) + " s is " + fmt(seconds / dt) + " steps of " + fmt(dt) +
                    " s, more than the " + fmt(kMaxSteps) + " a run may take");
}

long to_steps(TomlReader& r, const std::string& key, double seconds, double dt) {
  if (!(seconds > 0)) r.fail(key, "must be > 0");
  check_step_count(r, key, seconds, dt);
  const double n = std::round(seconds / dt);
  if (n < 1) r.fail(key, fmt(seconds) + " s is shorter than one time step (" + fmt(dt) + " s)");
  return static_cast<long>(n);
}

void check_explicit_overlaps(const TomlReader& r, const Scenario& sc) {
  const auto& p = sc.particles;
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return p[a].position[0] < p[b].position[0]; });
  double d_max = 0;
  for (const auto& q : p) d_max = std::max(d_max, q.diameter);
  for (std::size_t a = 0; a < order.size(); ++a) {
    const auto& pa = p[order[a]];
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const auto& pb = p[order[b]];
      if (pb.position[0] - pa.position[0] >= d_max) break;
      const double dx = pa.position[0] - pb.position[0], dy = pa.position[1] - pb.position[1],
                   dz = pa.position[2] - pb.position[2];
      const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double overlap = 0.5 * (pa.diameter + pb.diameter) - dist;
      // Touching is fine; a real overlap would start the run with a spurious explosion.
      if (overlap > 1e-9 * (pa.diameter + pb.diameter)) {
        const auto i = std::max(order[a], order[b]), j = std::min(order[a], order[b]);
        r.fail("particles[" + std::to_string(i) + "]",
               "overlaps particles[" + std::to_string(j) + "] by " + fmt(overlap * 1e3) + " mm");
      }
    }
  }
}

// dt against the Rayleigh time of every type that particles of the run have (a type declared
// but not used does not limit it; a packing file may hold any type).
void check_time_step(const TomlReader& r, const Scenario& sc) {
  std::vector<char> used(sc.types.size(), 0);
  const PackingSpec& pk = sc.packing;
  if (pk.method == PackingMethod::File) std::fill(used.begin(), used.end(), 1);
  if (pk.method == PackingMethod::Pour || pk.method == PackingMethod::Lattice)
    used[static_cast<std::size_t>(pk.bulk_type)] = 1;
  if (sc.droplet.enabled) used[static_cast<std::size_t>(sc.droplet.type)] = 1;
  for (const auto& q : sc.particles) used[static_cast<std::size_t>(q.type)] = 1;
  for (std::size_t i = 0; i < sc.types.size(); ++i) {
    if (!used[i]) continue;
    const ParticleType& t = sc.types[i];
    const double tr = rayleigh_time(t);
    if (sc.dt > sc.rayleigh_fraction * tr)
      r.fail("run.dt", fmt(sc.dt) + " s exceeds " + fmt(sc.rayleigh_fraction) +
                           " x the Rayleigh time of type '" + t.name + "' (" + fmt(tr) +
                           " s): use at most " + fmt(sc.rayleigh_fraction * tr) + " s");
  }
}

// [umf]: the sweep behind gas.Umf = "measure" (and umf.source, which `sim run` records).
void read_umf_spec(TomlReader& r, UmfSpec& u) {
  u.u_max = r.number("umf.u_max", u.u_max);
  u.u_min = r.number("umf.u_min", u.u_min);
  u.points = static_cast<int>(r.integer("umf.points", u.points));
  u.relax = r.number("umf.relax", u.relax);
  u.source = r.string("umf.source", u.source);
  if (!(u.u_min > 0)) r.fail("umf.u_min", "must be > 0");
  if (!(u.u_max > u.u_min)) r.fail("umf.u_max", "must be above umf.u_min");
  if (u.points < 2) r.fail("umf.points", "must be >= 2");
  if (!(u.relax > 0)) r.fail("umf.relax", "must be > 0");
  if (u.source != "given" && u.source != "measured" && u.source != "cached")
    r.fail("umf.source", "one of given, measured, cached (recorded by sim run)");
}

// [gas]: the CFD-DEM coupling (sim/gas/gas_settings.hpp). Needs the types, box and run.dt.
void read_gas(TomlReader& r, Scenario& sc) {
  GasSettings& g = sc.gas;
  g.model = r.string("gas.model", "none");
  sc.gas_model = g.model;
  if (!contains(gas_model_names(), g.model))
    r.fail("gas.model", "unknown gas model \"" + g.model +
                            "\" (known: " + quoted_names(gas_model_names()) + ")");
  g.density = r.number("gas.density", g.density);
  g.viscosity = r.number("gas.viscosity", g.viscosity);
  g.cell_size = r.number("gas.cell_size", g.cell_size);
  g.dt = r.number("gas.dt", g.dt);
  g.coupling_interval = static_cast<int>(r.integer("gas.coupling_interval", 0));
  g.drag = r.string("gas.drag", g.drag);
  g.void_fraction = r.string("gas.void_fraction", g.void_fraction);
  g.alpha_min = r.number("gas.alpha_min", g.alpha_min);
  g.eps_clamp = r.number("gas.eps_clamp", g.eps_clamp);
  g.tolerance = r.number("gas.tolerance", g.tolerance);
  g.max_iterations = static_cast<int>(r.integer("gas.max_iterations", g.max_iterations));
  g.preconditioner = r.string("gas.preconditioner", g.preconditioner);
  g.two_way = r.boolean("gas.two_way", g.two_way);
  const auto U = r.optional_number("gas.U");
  const auto ratio = r.optional_number("gas.U_over_Umf");
  // gas.Umf: a number [m/s], or "measure" (resolved by sim/io/umf_cache before the run).
  std::optional<double> umf;
  if (r.is_string("gas.Umf")) {
    const std::string w = r.string("gas.Umf", "");
    if (w != "measure") r.fail("gas.Umf", "a velocity in m/s or \"measure\" (got \"" + w + "\")");
    sc.umf.measure = true;
  } else {
    umf = r.optional_number("gas.Umf");
  }
  read_umf_spec(r, sc.umf);
  if (g.model == "none") return;
  if (!(g.density > 0 && std::isfinite(g.density))) r.fail("gas.density", "must be > 0");
  if (!(g.viscosity > 0 && std::isfinite(g.viscosity))) r.fail("gas.viscosity", "must be > 0");
  if (U && ratio) r.fail("gas.U_over_Umf", "give either gas.U or gas.U_over_Umf, not both");
  if (ratio) {
    if (!(*ratio > 0 && std::isfinite(*ratio))) r.fail("gas.U_over_Umf", "must be > 0");
    g.U_over_Umf = *ratio;
    // With "measure", U stays 0 until sim/io/umf_cache resolves Umf (a scenario run unresolved
    // is refused there).
    if (!sc.umf.measure) {
      if (!umf)
        r.fail("gas.Umf",
               "required with gas.U_over_Umf: a velocity, or \"measure\" (or `sim umf` by hand)");
      if (!(*umf > 0 && std::isfinite(*umf))) r.fail("gas.Umf", "must be > 0");
      g.Umf = *umf;
      g.U = *ratio * *umf;
    }
  } else {
    if (sc.umf.measure) r.fail("gas.Umf", "\"measure\" goes with gas.U_over_Umf");
    if (!U) r.fail("gas.U", "required with gas.model = \"vans\" (or gas.U_over_Umf)");
    if (!(*U > 0 && std::isfinite(*U))) r.fail("gas.U", "must be > 0 (got " + fmt(*U) + " m/s)");
    g.U = *U;
    if (umf) g.Umf = *umf;
  }
  double d_max = 0;
  for (const auto& t : sc.types) d_max = std::max(d_max, t.diameter);
  if (!(g.cell_size > 0 && std::isfinite(g.cell_size))) r.fail("gas.cell_size", "must be > 0");
  if (g.cell_size < 2 * d_max)
    r.fail("gas.cell_size",
           fmt(g.cell_size) + " m is smaller than 2 particle diameters (" + fmt(2 * d_max) + " m)");
  const GasGrid grid = grid_covering(sc.box.width, sc.box.height, sc.box.thickness, g.cell_size);
  if (grid.nx == 0 || grid.ny == 0 || grid.nz == 0)
    r.fail("gas.cell_size", "the grid does not cover the box: " + fmt(sc.box.width) + " x " +
                                fmt(sc.box.height) + " x " + fmt(sc.box.thickness) +
                                " m is not a whole number of " + fmt(g.cell_size) + " m cells");
  if (grid.ny < 2) r.fail("gas.cell_size", "the grid needs at least 2 cells in height");
  if (!(g.dt > 0 && std::isfinite(g.dt))) r.fail("gas.dt", "must be > 0");
  const double per = g.dt / sc.dt;
  const long per_cfd = std::lround(per);
  if (per_cfd < 1 || std::abs(per - static_cast<double>(per_cfd)) > 1e-6 * per)
    r.fail("gas.dt",
           fmt(g.dt) + " s is not a whole number of DEM steps (run.dt = " + fmt(sc.dt) + " s)");
  if (g.coupling_interval < 0) r.fail("gas.coupling_interval", "must be >= 1 DEM steps");
  if (g.coupling_interval > 0 && g.coupling_interval % per_cfd != 0)
    r.fail("gas.coupling_interval",
           "must be a whole number of CFD steps (" + std::to_string(per_cfd) + " DEM steps)");
  if (!contains(drag_law_names(), g.drag))
    r.fail("gas.drag",
           "unknown drag law \"" + g.drag + "\" (known: " + quoted_names(drag_law_names()) + ")");
  if (!contains(void_fraction_names(), g.void_fraction))
    r.fail("gas.void_fraction", "unknown model \"" + g.void_fraction +
                                    "\" (known: " + quoted_names(void_fraction_names()) + ")");
  if (!(g.alpha_min > 0 && g.alpha_min < 1)) r.fail("gas.alpha_min", "must be in (0, 1)");
  if (!(g.eps_clamp >= 0 && g.eps_clamp < 1)) r.fail("gas.eps_clamp", "must be in [0, 1)");
  if (!(g.tolerance > 0 && g.tolerance < 1)) r.fail("gas.tolerance", "must be in (0, 1)");
  if (g.max_iterations < 1) r.fail("gas.max_iterations", "must be >= 1");
  if (g.preconditioner != "multigrid" && g.preconditioner != "ic")
    r.fail("gas.preconditioner",
           "unknown preconditioner \"" + g.preconditioner + "\" (multigrid, ic)");
}

Scenario read(TomlReader& r, const std::string& name, std::string text) {
  Scenario sc;
  sc.file = name;
  sc.text = std::move(text);

  // Types: TABLE I's 'bulk' and 'droplet' are always there, so a scenario (or a --set) may change
  // just one property of one of them without losing the other; any other declared type is added
  // and must give its properties.
  sc.types = table_one();
  for (const auto& n : r.table_keys("types")) {
    const auto it = std::find_if(sc.types.begin(), sc.types.end(),
                                 [&](const ParticleType& t) { return t.name == n; });
    if (it != sc.types.end())
      *it = read_type(r, n, &*it);
    else
      sc.types.push_back(read_type(r, n, nullptr));
  }

  sc.box.width = r.number("box.width", sc.box.width);
  sc.box.height = r.number("box.height", sc.box.height);
  sc.box.thickness = r.number("box.thickness", sc.box.thickness);
  for (const char* k : {"box.width", "box.height", "box.thickness"})
    if (!(r.number(k, 1) > 0)) r.fail(k, "must be > 0");
  sc.lid = r.boolean("box.lid", sc.lid);

  sc.g = r.number("gravity.g", sc.g);
  if (!(sc.g >= 0)) r.fail("gravity.g", "must be >= 0 (it acts along -y)");
  sc.vibration.amplitude = r.number("vibration.amplitude", sc.vibration.amplitude);
  sc.vibration.frequency = r.number("vibration.frequency", sc.vibration.frequency);
  if (!(sc.vibration.amplitude >= 0)) r.fail("vibration.amplitude", "must be >= 0");
  if (!(sc.vibration.frequency >= 0)) r.fail("vibration.frequency", "must be >= 0");
  if (!(sc.vibration.amplitude <= sc.box.height))
    r.fail("vibration.amplitude", fmt(sc.vibration.amplitude) + " m is more than the box height (" +
                                      fmt(sc.box.height) + " m)");

  // Contact law.
  const std::string mixing = r.string("contact.mixing", "min");
  if (mixing == "min")
    sc.mixing = Mixing::Min;
  else if (mixing == "mean")
    sc.mixing = Mixing::Mean;
  else
    r.fail("contact.mixing", "expected \"min\" or \"mean\", got \"" + mixing + "\"");
  sc.wall_type =
      type_index(r, sc.types, "contact.wall_type", r.string("contact.wall_type", "bulk"));
  for (const auto& a : r.table_keys("contact.pair")) {
    for (const auto& b : r.table_keys("contact.pair." + a)) {
      const std::string p = "contact.pair." + a + "." + b;
      PairOverride o;
      o.a = type_index(r, sc.types, p, a);
      o.b = type_index(r, sc.types, p, b);
      o.restitution = r.optional_number(p + ".restitution");
      o.friction = r.optional_number(p + ".friction");
      if (o.restitution && !(*o.restitution > 0 && *o.restitution <= 1))
        r.fail(p + ".restitution", "must be in (0, 1]");
      if (o.friction && !(*o.friction >= 0)) r.fail(p + ".friction", "must be >= 0");
      sc.pair_overrides.push_back(o);
    }
  }
  double d_max = 0;
  for (const auto& t : sc.types) d_max = std::max(d_max, t.diameter);
  sc.skin = r.number("contact.skin", 0.2 * d_max);
  if (!(sc.skin > 0)) r.fail("contact.skin", "must be > 0");
  const std::string reset = r.string("contact.history_reset", "separation");
  if (reset == "separation")
    sc.history_reset = HistoryReset::Separation;
  else if (reset == "rebuild")
    sc.history_reset = HistoryReset::Rebuild;
  else
    r.fail("contact.history_reset",
           "expected \"separation\" or \"rebuild\", got \"" + reset + "\"");
  sc.contact_model = r.string("contact.model", sc.contact_model);
  if (!contains(contact_model_names(), sc.contact_model))
    r.fail("contact.model", "unknown contact law \"" + sc.contact_model +
                                "\" (known: " + quoted_names(contact_model_names()) + ")");
  sc.tangential_model = r.string("contact.tangential", sc.tangential_model);
  if (!contains(tangential_model_names(), sc.tangential_model))
    r.fail("contact.tangential", "unknown tangential model \"" + sc.tangential_model +
                                     "\" (known: " + quoted_names(tangential_model_names()) + ")");
  if (sc.contact_model == "hertz_mindlin" && sc.tangential_model != "history")
    r.fail("contact.tangential", "\"hertz_mindlin\" has tangential history; for \"" +
                                     sc.tangential_model + "\" use contact.model = \"hertz\"");
  const std::optional<double> v_char = r.optional_number("contact.characteristic_velocity");
  if (v_char && !(*v_char > 0)) r.fail("contact.characteristic_velocity", "must be > 0 [m/s]");
  if (sc.contact_model == "hooke" && !v_char)
    r.fail("contact.characteristic_velocity",
           "contact.model = \"hooke\" needs it: the impact speed [m/s] its stiffness is set for");
  if (v_char && sc.contact_model != "hooke")
    r.fail("contact.characteristic_velocity", "only contact.model = \"hooke\" uses it");
  sc.law.characteristic_velocity = v_char.value_or(0.0);
  sc.law.tangential_damping = r.boolean("contact.tangential_damping", true);
  if (!sc.law.tangential_damping && sc.contact_model != "hooke")
    r.fail("contact.tangential_damping", "only contact.model = \"hooke\" can switch it off");
  sc.neighbor_search = r.string("neighbor.search", sc.neighbor_search);
  if (!contains(neighbor_search_names(), sc.neighbor_search))
    r.fail("neighbor.search", "unknown neighbour search \"" + sc.neighbor_search +
                                  "\" (known: " + quoted_names(neighbor_search_names()) + ")");
  sc.rayleigh_fraction = r.number("contact.rayleigh_fraction", sc.rayleigh_fraction);
  if (!(sc.rayleigh_fraction > 0 && sc.rayleigh_fraction <= 1))
    r.fail("contact.rayleigh_fraction", "must be in (0, 1]");

  // Time.
  sc.dt = r.number("run.dt", sc.dt);
  if (!(sc.dt > 0)) r.fail("run.dt", "must be > 0");
  if (!(sc.dt >= 1e-12)) r.fail("run.dt", fmt(sc.dt) + " s is below the smallest step, 1e-12 s");
  sc.duration = r.number("run.duration", sc.duration);
  if (!(sc.duration >= 0)) r.fail("run.duration", "must be >= 0");
  check_step_count(r, "run.duration", sc.duration, sc.dt);
  // δ = A sin(2πft) (II.A) needs a few tens of steps per period to be a vibration at all.
  if (sc.vibration.frequency * sc.dt > 1.0 / 20)
    r.fail("vibration.frequency", fmt(sc.vibration.frequency) +
                                      " Hz leaves fewer than 20 steps of " + fmt(sc.dt) +
                                      " s per period: at most " + fmt(1.0 / (20 * sc.dt)) + " Hz");
  sc.steps = static_cast<long>(std::llround(sc.duration / sc.dt));
  const long seed = r.integer("run.seed", 1);
  if (seed < 0) r.fail("run.seed", "must be >= 0");
  sc.seed = static_cast<std::uint64_t>(seed);

  read_gas(r, sc);

  // Output.
  sc.output.snapshot_every =
      to_steps(r, "output.snapshot_interval", r.number("output.snapshot_interval", 0.02), sc.dt);
  const double ck = r.number("output.checkpoint_interval", 0.5);
  sc.output.checkpoint_every = ck == 0 ? 0 : to_steps(r, "output.checkpoint_interval", ck, sc.dt);
  sc.output.contacts = r.boolean("output.contacts", false);
  sc.output.double_precision = r.boolean("output.double_precision", false);

  // Packing.
  PackingSpec& pk = sc.packing;
  const std::string method = r.string("packing.method", "pour");
  if (method == "pour")
    pk.method = PackingMethod::Pour;
  else if (method == "lattice")
    pk.method = PackingMethod::Lattice;
  else if (method == "particles")
    pk.method = PackingMethod::Particles;
  else if (method == "file")
    pk.method = PackingMethod::File;
  else
    r.fail("packing.method", "expected pour, lattice, particles or file, got \"" + method + "\"");
  pk.height = r.number("packing.height", pk.height);
  if (!(pk.height > 0)) r.fail("packing.height", "must be > 0");
  if (pk.height > sc.box.height &&
      (pk.method == PackingMethod::Pour || pk.method == PackingMethod::Lattice))
    r.fail("packing.height",
           fmt(pk.height) + " m is above the box height " + fmt(sc.box.height) + " m");
  pk.bulk_type =
      type_index(r, sc.types, "packing.bulk_type", r.string("packing.bulk_type", "bulk"));
  pk.cache = r.boolean("packing.cache", pk.cache);
  pk.cache_dir = r.string("packing.cache_dir", "");
  pk.settle_speed = r.number("packing.settle_speed", pk.settle_speed);
  pk.max_settle_time = r.number("packing.max_settle_time", pk.max_settle_time);
  pk.lattice_spacing = r.number("packing.lattice_spacing", pk.lattice_spacing);
  pk.lattice_jitter = r.number("packing.lattice_jitter", pk.lattice_jitter);
  pk.lattice_speed = r.number("packing.lattice_speed", pk.lattice_speed);
  if (!(pk.settle_speed > 0)) r.fail("packing.settle_speed", "must be > 0");
  if (!(pk.max_settle_time > 0)) r.fail("packing.max_settle_time", "must be > 0");
  if (!(pk.lattice_jitter >= 0)) r.fail("packing.lattice_jitter", "must be >= 0");
  if (!(pk.lattice_spacing >= 1 + 2 * pk.lattice_jitter))
    r.fail("packing.lattice_spacing",
           "must be >= 1 + 2 x lattice_jitter, or the lattice starts with overlaps");
  if (!(pk.lattice_speed >= 0)) r.fail("packing.lattice_speed", "must be >= 0");
  const std::string file = r.string("packing.file", "");
  if (pk.method == PackingMethod::File) {
    if (file.empty()) r.fail("packing.file", "required with method = \"file\"");
    pk.file = file;
    if (pk.file.is_relative() && !sc.file.empty())
      pk.file = std::filesystem::path(sc.file).parent_path() / pk.file;
  }
  const double d_bulk = sc.types[static_cast<std::size_t>(pk.bulk_type)].diameter;
  if (pk.method == PackingMethod::Pour || pk.method == PackingMethod::Lattice) {
    if (sc.box.thickness < d_bulk)
      r.fail("box.thickness", "thinner than one bulk particle (" + fmt(d_bulk) + " m)");
    if (sc.box.width < d_bulk) r.fail("box.width", "narrower than one bulk particle");
  }

  // Droplet (cut out of the packing, II.B.2).
  DropletSpec& dr = sc.droplet;
  dr.enabled = r.boolean("droplet.enabled", pk.method == PackingMethod::Pour);
  dr.type = type_index(r, sc.types, "droplet.type", r.string("droplet.type", "droplet"));
  dr.size = r.number("droplet.size", dr.size);
  dr.depth = r.number("droplet.depth", dr.depth);
  dr.center_x = r.number("droplet.center_x", 0.5 * sc.box.width);
  if (dr.enabled) {
    if (pk.method != PackingMethod::Pour)
      r.fail("droplet.enabled", "a droplet needs packing.method = \"pour\"");
    if (!(dr.size > 0)) r.fail("droplet.size", "must be > 0");
    const double bottom = pk.height - dr.depth;
    if (!(dr.depth >= 0)) r.fail("droplet.depth", "must be >= 0");
    if (bottom < 0)
      r.fail("droplet.depth", "droplet outside the bed: its bottom edge would be " + fmt(-bottom) +
                                  " m below the floor");
    if (bottom + dr.size > pk.height + 1e-12)
      r.fail("droplet.size", "droplet outside the bed: its top edge (" + fmt(bottom + dr.size) +
                                 " m) is above the bed surface (" + fmt(pk.height) + " m)");
    if (dr.center_x - 0.5 * dr.size < 0 || dr.center_x + 0.5 * dr.size > sc.box.width)
      r.fail("droplet.center_x",
             "droplet outside the bed: it spans x = " + fmt(dr.center_x - 0.5 * dr.size) + " .. " +
                 fmt(dr.center_x + 0.5 * dr.size) + " m in a box " + fmt(sc.box.width) + " m wide");
    const double d_drop = sc.types[static_cast<std::size_t>(dr.type)].diameter;
    if (dr.size < 2 * d_drop) r.fail("droplet.size", "smaller than two droplet particles");
  }

  // Explicit particles.
  const std::size_t np = r.array_size("particles");
  if (pk.method == PackingMethod::Particles && np == 0)
    r.fail("particles", "packing.method = \"particles\" needs a [[particles]] list");
  if (pk.method != PackingMethod::Particles && np > 0)
    r.fail("particles", "only read with packing.method = \"particles\"");
  for (std::size_t i = 0; i < np; ++i) {
    const std::string p = "particles[" + std::to_string(i) + "]";
    r.array_table("particles", i);
    ExplicitParticle q;
    q.type = type_index(r, sc.types, p + ".type", r.string(p + ".type", "bulk"));
    q.diameter = r.number(p + ".diameter", sc.types[static_cast<std::size_t>(q.type)].diameter);
    if (!(q.diameter > 0)) r.fail(p + ".diameter", "must be > 0 (got " + fmt(q.diameter) + " m)");
    const auto pos = r.vector3(p + ".position");
    if (!pos) r.fail(p + ".position", "missing");
    q.position = *pos;
    q.velocity = r.vector3(p + ".velocity").value_or(std::array<double, 3>{});
    q.angular_velocity = r.vector3(p + ".angular_velocity").value_or(std::array<double, 3>{});
    const double rad = 0.5 * q.diameter;
    const double lim[3] = {sc.box.width, sc.box.height, sc.box.thickness};
    for (int a = 0; a < 3; ++a) {
      const double c = q.position[static_cast<std::size_t>(a)];
      const bool top_open = a == 1 && !sc.lid;
      if (c - rad < -1e-12 || (!top_open && c + rad > lim[a] + 1e-12))
        r.fail(p + ".position", "the particle sticks out of the box");
    }
    sc.particles.push_back(q);
  }
  check_explicit_overlaps(r, sc);
  check_time_step(r, sc);

  r.reject_unknown();
  return sc;
}

}  // namespace

std::string Scenario::overrides_text() const {
  std::string s;
  for (const auto& o : overrides) s += o + "\n";
  return s;
}

std::vector<std::string> split_overrides(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) v.push_back(line);
  return v;
}

Materials Scenario::materials() const {
  return Materials(types, wall_type, mixing, pair_overrides);
}

DemSettings Scenario::dem_settings() const {
  DemSettings d;
  d.dt = dt;
  d.gravity = {0, -g, 0};
  d.vibration = vibration;
  d.box = box;
  d.skin = skin;
  d.history_reset = history_reset;
  d.contact_model = contact_model;
  d.tangential_model = tangential_model;
  d.law = law;
  d.neighbor_search = neighbor_search;
  return d;
}

Scenario parse_scenario(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << name << ":" << e.source().begin.line << ":" << e.source().begin.column;
    throw Error(where.str(), std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(root, o);
  TomlReader r(root, name);
  Scenario sc = read(r, name, text);
  sc.overrides = overrides;
  return sc;
}

Scenario load_scenario(const std::filesystem::path& path,
                       const std::vector<std::string>& overrides) {
  if (std::filesystem::is_directory(path))
    throw Error(path.string(), "is a folder, not a scenario file (.toml)");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error(path.string(),
                "no such scenario file (a preset's name works too: `sim presets` lists them)");
  std::ifstream f(path);
  if (!f) throw Error(path.string(), "cannot read the scenario file");
  std::stringstream s;
  s << f.rdbuf();
  Scenario sc = parse_scenario(s.str(), path.string(), overrides);
  // Checked here and not in parse_scenario: a resumed run re-parses the stored scenario and
  // needs no packing file any more.
  if (sc.packing.method == PackingMethod::File &&
      !std::filesystem::is_regular_file(sc.packing.file))
    throw Error::at_key(sc.file, "packing.file", "no such file: " + sc.packing.file.string());
  return sc;
}

}  // namespace gd::sim
