#include "sim/scene/packing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <sstream>

#include "core/content_hash.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/dem/state_io.hpp"
#include "sim/dem/uniform_grid.hpp"
#include "sim/scene/lattice.hpp"
#include "sim/scene/simulation_builder.hpp"

namespace gd::sim {

namespace {

// Bump when the preparation procedure changes, so stale cache entries are not reused.
constexpr int kPackingAlgorithm = 3;
// Random loose packing of monodisperse spheres between close walls; only sizes the pour.
constexpr double kPackingFraction = 0.58;

double sphere_volume(double d) {
  return std::numbers::pi / 6.0 * d * d * d;
}

// The existing particles binned on a grid, to keep new lattice sites from overlapping them.
class Occupancy {
 public:
  Occupancy(const System& s, double cell) : s_(s) {
    if (s.size() == 0) return;
    Vec3 lo = s.x[0], hi = s.x[0];
    for (const auto& p : s.x) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    const auto cells = [cell](double a, double b) { return static_cast<int>((b - a) / cell) + 1; };
    grid_ = UniformGrid({cells(lo.x, hi.x), cells(lo.y, hi.y), cells(lo.z, hi.z)}, cell, lo,
                        UniformGrid::Layout::ThinZFastest);
    start_.assign(grid_.cells() + 1, 0);
    std::vector<std::size_t> c(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) ++start_[(c[i] = grid_.cell_index(s.x[i])) + 1];
    for (std::size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
    items_.resize(s.size());
    auto fill = start_;
    for (std::size_t i = 0; i < s.size(); ++i) items_[fill[c[i]]++] = i;
  }
  // True when a sphere (p, r) would overlap an existing particle (r no larger than the cell
  // edge less the largest radius, so the 27 cells around p's hold every candidate).
  bool overlaps(Vec3 p, double r) const {
    if (items_.empty()) return false;
    // A site beyond the grid is clamped to its edge cell: the cells around that one still
    // hold every particle within reach of it.
    const auto c = grid_.cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if (x < 0 || y < 0 || z < 0 || x >= grid_.nx || y >= grid_.ny || z >= grid_.nz) continue;
          const std::size_t k = grid_.index(x, y, z);
          for (std::size_t e = start_[k]; e < start_[k + 1]; ++e) {
            const std::size_t i = items_[e];
            const double rr = r + s_.radius[i];
            if (norm2(p - s_.x[i]) < rr * rr) return true;
          }
        }
    return false;
  }

 private:
  const System& s_;
  UniformGrid grid_;
  std::vector<std::size_t> start_, items_;
};

// Removes particles (keep[i] == 0), renumbering ids densely and the history with them.
void remove(System& s, ContactHistory& h, const std::vector<char>& keep) {
  std::vector<std::int32_t> new_id(s.size(), -1);
  std::int32_t next = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (keep[i]) new_id[static_cast<std::size_t>(s.id[i])] = next++;
  s.remove_if_not(keep);
  // remove_if_not numbers ids in the current order, as new_id does.
  h = h.remapped(new_id);
}

class Preparation {
 public:
  Preparation(const Scenario& sc, bool quiet)
      : sc_(sc), rest_(sc), quiet_(quiet), materials_(sc.materials()), rng_(sc.seed) {
    // The packing is prepared at rest, without the gas.
    rest_.vibration = {};
    rest_.gas.model = "none";
    settings_ = rest_.dem_settings();
  }

  Packing run() {
    const ParticleType& bulk = type(sc_.packing.bulk_type);
    const double H = sc_.packing.height;
    // 1. Pour the bulk to a random packing of the bed height.
    for (int attempt = 0;; ++attempt) {
      const double top = surface();
      const double missing = H - top;
      if (missing <= 0.5 * bulk.diameter) break;
      if (attempt == 6)
        throw Error("packing", "the bed did not reach packing.height after 6 pours");
      const double layer_bottom = s_.size() ? top + 0.5 * bulk.diameter : 0.0;
      pour(sc_.packing.bulk_type, 0, sc_.box.width, layer_bottom, (missing + bulk.diameter) * 1.10);
      settle("packing: pour bulk");
      trim(H);
    }
    // 2.-3. Cut the droplet's cuboid, fill it, top up.
    if (sc_.droplet.enabled) {
      const DropletSpec& d = sc_.droplet;
      const double x0 = d.center_x - 0.5 * d.size, x1 = d.center_x + 0.5 * d.size;
      const double y0 = H - d.depth, y1 = y0 + d.size;
      std::vector<char> keep(s_.size(), 1);
      for (std::size_t i = 0; i < s_.size(); ++i)
        if (s_.x[i].x >= x0 && s_.x[i].x <= x1 && s_.x[i].y >= y0) keep[i] = 0;
      remove(s_, history_, keep);
      for (std::size_t i = 0; i < s_.size(); ++i) s_.freeze(i);
      // The experiment's retaining walls (II.A): they keep the poured particles in the column
      // (the frozen bulk beyond them does not feel them).
      const std::vector<PlaneWall> retaining{{{1, 0, 0}, x0, "retaining left"},
                                             {{-1, 0, 0}, -x1, "retaining right"}};
      // Pour droplet particles into the column until the cuboid is full.
      for (int attempt = 0;; ++attempt) {
        const double top = column_top(x0, x1, d.type, y0);
        if (y1 - top <= 0.5 * type(d.type).diameter) break;
        if (attempt == 6) throw Error("packing", "the droplet cuboid did not fill after 6 pours");
        pour(d.type, x0, x1, std::max(y0, top), (y1 - top + type(d.type).diameter) * 1.15);
        settle_region("packing: fill droplet", retaining, x0, x1);
        trim_type(d.type, y1);
      }
      for (std::size_t i = 0; i < s_.size(); ++i) s_.freeze(i);
      // Top up the column with bulk particles to the bed height.
      const double top = column_top(x0, x1, -1, y0);
      if (H - top > 0.5 * bulk.diameter) {
        pour(sc_.packing.bulk_type, x0, x1, top, (H - top + bulk.diameter) * 1.25);
        settle_region("packing: top up", retaining, x0, x1);
        trim(H);
      }
    }
    // 4. Release everything and let it settle once more.
    s_.unfreeze_all();
    settle("packing: settle");
    trim(H);
    Packing p;
    for (std::size_t i = 0; i < s_.size(); ++i) {
      s_.v[i] = {};
      s_.omega[i] = {};
      s_.f[i] = {};
      s_.torque[i] = {};
    }
    p.particles = sorted_by_id(s_);
    p.history = history_;
    p.surface = surface();
    return p;
  }

 private:
  const ParticleType& type(int t) const { return sc_.types[static_cast<std::size_t>(t)]; }

  double surface() const {
    double top = 0;
    for (std::size_t i = 0; i < s_.size(); ++i) top = std::max(top, s_.x[i].y + s_.radius[i]);
    return top;
  }

  // Highest particle top within x in [x0, x1] (of type t, or any when t < 0), at least `floor`.
  double column_top(double x0, double x1, int t, double floor) const {
    double top = floor;
    for (std::size_t i = 0; i < s_.size(); ++i)
      if (s_.x[i].x >= x0 && s_.x[i].x <= x1 && (t < 0 || s_.type[i] == t))
        top = std::max(top, s_.x[i].y + s_.radius[i]);
    return top;
  }

  // Adds a jittered lattice of type t over x in [x0, x1], the full thickness, from `bottom`
  // up, with enough particles for a random packing `height` tall; sites that would overlap
  // existing particles are skipped.
  void pour(int t, double x0, double x1, double bottom, double height) {
    const ParticleType& pt = type(t);
    const double d = pt.diameter, r = 0.5 * d;
    const double jitter = sc_.packing.lattice_jitter * d;
    const double spacing = sc_.packing.lattice_spacing * d;
    const double T = sc_.box.thickness;
    const double wanted = std::ceil(kPackingFraction * (x1 - x0) * T * height / sphere_volume(d));
    LatticeSpec spec;
    spec.spacing = spacing;
    spec.jitter = jitter;
    const auto centred = [&](double a, double b, double& lo, double& hi) {
      // Centre the lattice in [a + r + jitter, b − r − jitter].
      lo = a + r + jitter;
      hi = b - r - jitter;
      if (hi < lo) lo = hi = 0.5 * (a + b);
      const double n = std::floor((hi - lo) / spacing);
      const double slack = (hi - lo) - n * spacing;
      lo += 0.5 * slack;
      hi = lo + n * spacing;
    };
    centred(x0, x1, spec.lo.x, spec.hi.x);
    centred(0, T, spec.lo.z, spec.hi.z);
    const double per_layer = (std::floor((spec.hi.x - spec.lo.x) / spacing + 1e-9) + 1) *
                             (std::floor((spec.hi.z - spec.lo.z) / spacing + 1e-9) + 1);
    const double layers = std::ceil(wanted / per_layer);
    spec.lo.y = bottom + r + jitter;
    spec.hi.y = spec.lo.y + (layers - 1) * spacing;
    const Occupancy occ(s_, 2 * max_radius());
    for (Vec3 p : jittered_lattice(spec, rng_)) {
      p.x = std::clamp(p.x, x0 + r, x1 - r);
      p.z = std::clamp(p.z, r, T - r);
      if (occ.overlaps(p, r)) continue;
      s_.add(p, r, pt.density, t);
      const double u = sc_.packing.lattice_speed;
      s_.v.back() = {rng_.uniform(-u, u), rng_.uniform(-u, u), rng_.uniform(-u, u)};
    }
  }

  double max_radius() const {
    double m = 0;
    for (const auto& t : sc_.types) m = std::max(m, 0.5 * t.diameter);
    return m;
  }

  void trim(double h) {
    std::vector<char> keep(s_.size(), 1);
    for (std::size_t i = 0; i < s_.size(); ++i) keep[i] = s_.x[i].y + s_.radius[i] <= h;
    remove(s_, history_, keep);
  }

  void trim_type(int t, double h) {
    std::vector<char> keep(s_.size(), 1);
    for (std::size_t i = 0; i < s_.size(); ++i)
      keep[i] = s_.type[i] != t || s_.x[i].y + s_.radius[i] <= h;
    remove(s_, history_, keep);
  }

  // settle() on the particles of the column [x0, x1] and a margin of frozen neighbours only: the
  // rest of the bed is frozen and out of reach, so computing it would change nothing.
  void settle_region(const std::string& stage, const std::vector<PlaneWall>& extra, double x0,
                     double x1) {
    const double margin = 4 * max_radius() + 2 * sc_.skin;
    std::vector<std::int32_t> members;  // indices into s_
    std::vector<std::int32_t> sub_of_id(s_.size(), -1);
    System sub;
    for (std::size_t i = 0; i < s_.size(); ++i)
      if ((s_.x[i].x >= x0 - margin && s_.x[i].x <= x1 + margin) || s_.inv_mass[i] > 0) {
        sub_of_id[static_cast<std::size_t>(s_.id[i])] = static_cast<std::int32_t>(members.size());
        members.push_back(static_cast<std::int32_t>(i));
        sub.add(s_.x[i], s_.radius[i], 1.0, s_.type[i]);
        const std::size_t k = sub.size() - 1;
        sub.v[k] = s_.v[i];
        sub.omega[k] = s_.omega[i];
        sub.mass[k] = s_.mass[i];
        sub.inv_mass[k] = s_.inv_mass[i];
        sub.inv_inertia[k] = s_.inv_inertia[i];
      }
    // Histories among the members move into the sub-system; the others stay.
    ContactHistory outside;
    ContactHistory inside = history_.remapped(sub_of_id, &outside);
    System full = std::move(s_);
    s_ = std::move(sub);
    history_ = std::move(inside);
    settle(stage, extra);
    // Back into the full bed.
    for (std::size_t k = 0; k < s_.size(); ++k) {
      const auto i = static_cast<std::size_t>(members[static_cast<std::size_t>(s_.id[k])]);
      full.x[i] = s_.x[k];
      full.v[i] = s_.v[k];
      full.omega[i] = s_.omega[k];
    }
    std::vector<std::int32_t> full_id(members.size());
    for (std::size_t k = 0; k < members.size(); ++k)
      full_id[k] = full.id[static_cast<std::size_t>(members[k])];
    outside.append(history_.remapped(full_id));
    s_ = std::move(full);
    history_ = std::move(outside);
  }

  // Runs the DEM (no lid, no vibration) until no particle is faster than settle_speed.
  void settle(const std::string& stage, const std::vector<PlaneWall>& extra = {}) {
    WallSet walls = WallSet::box(sc_.box, false);
    const auto box_walls = static_cast<std::int32_t>(walls.size());
    for (const auto& w : extra) walls.add(w);
    Simulation sim = build_simulation(rest_, std::move(s_), std::move(history_), {walls, {}});
    const long check = std::max(1L, std::lround(0.01 / settings_.dt));
    const long max_steps = std::lround(sc_.packing.max_settle_time / settings_.dt);
    const double v2 = sc_.packing.settle_speed * sc_.packing.settle_speed;
    Progress progress(stage, max_steps, quiet_, "steps");
    for (long done = 0; done < max_steps;) {
      const long n = std::min(check, max_steps - done);
      sim.run(n);
      done += n;
      progress.advance(n);
      const System& q = sim.system();
      double worst = 0;
      for (std::size_t i = 0; i < q.size(); ++i)
        if (q.inv_mass[i] > 0) worst = std::max(worst, norm2(q.v[i]));
      if (worst < v2) break;
    }
    progress.finish();
    history_ = sim.history();
    s_ = std::move(sim.system());
    // Forget the contacts with temporary walls (their indices mean other walls later).
    history_.keep_walls_below(box_walls);
  }

  const Scenario& sc_;
  Scenario rest_;  // sc_ at rest and without gas: what the settling runs
  bool quiet_;
  Materials materials_;
  DemSettings settings_;
  Random rng_;
  System s_;
  ContactHistory history_;
};

Packing lattice_packing(const Scenario& sc) {
  const ParticleType& t = sc.types[static_cast<std::size_t>(sc.packing.bulk_type)];
  const double d = t.diameter, r = 0.5 * d;
  LatticeSpec spec;
  spec.spacing = sc.packing.lattice_spacing * d;
  spec.jitter = sc.packing.lattice_jitter * d;
  spec.lo = {r + spec.jitter, r + spec.jitter, r + spec.jitter};
  spec.hi = {sc.box.width - r - spec.jitter, sc.packing.height - r - spec.jitter,
             sc.box.thickness - r - spec.jitter};
  if (spec.hi.z < spec.lo.z) spec.lo.z = spec.hi.z = 0.5 * sc.box.thickness;
  Random rng(sc.seed);
  Packing p;
  for (const Vec3& q : jittered_lattice(spec, rng))
    p.particles.add(q, r, t.density, sc.packing.bulk_type);
  if (p.particles.size() == 0)
    throw Error::at_key(sc.file, "packing.height", "too low for one layer of particles");
  for (std::size_t i = 0; i < p.particles.size(); ++i)
    p.surface = std::max(p.surface, p.particles.x[i].y + r);
  return p;
}

Packing explicit_packing(const Scenario& sc) {
  Packing p;
  for (const auto& q : sc.particles) {
    const ParticleType& t = sc.types[static_cast<std::size_t>(q.type)];
    p.particles.add({q.position[0], q.position[1], q.position[2]}, 0.5 * q.diameter, t.density,
                    q.type);
    p.particles.v.back() = {q.velocity[0], q.velocity[1], q.velocity[2]};
    p.particles.omega.back() = {q.angular_velocity[0], q.angular_velocity[1],
                                q.angular_velocity[2]};
    p.surface = std::max(p.surface, q.position[1] + 0.5 * q.diameter);
  }
  return p;
}

}  // namespace

std::string packing_key(const Scenario& sc) {
  std::ostringstream k;
  k.precision(17);
  k << "granudrop packing algorithm " << kPackingAlgorithm << "\n";
  for (const auto& t : sc.types)
    k << "type " << t.name << " d=" << t.diameter << " rho=" << t.density
      << " E=" << t.youngs_modulus << " nu=" << t.poisson_ratio << " e=" << t.restitution
      << " mu=" << t.friction << "\n";
  k << "wall_type=" << sc.wall_type << " mixing=" << static_cast<int>(sc.mixing) << "\n";
  for (const auto& o : sc.pair_overrides)
    k << "pair " << o.a << " " << o.b << " e=" << o.restitution.value_or(-1)
      << " mu=" << o.friction.value_or(-1) << "\n";
  k << "box " << sc.box.width << " " << sc.box.height << " " << sc.box.thickness << "\n";
  k << "g=" << sc.g << " dt=" << sc.dt << " skin=" << sc.skin << " seed=" << sc.seed << "\n";
  const PackingSpec& p = sc.packing;
  k << "height=" << p.height << " bulk=" << p.bulk_type << " settle_speed=" << p.settle_speed
    << " max_settle_time=" << p.max_settle_time << " spacing=" << p.lattice_spacing
    << " jitter=" << p.lattice_jitter << " speed=" << p.lattice_speed << "\n";
  const DropletSpec& d = sc.droplet;
  k << "droplet enabled=" << d.enabled;
  if (d.enabled)
    k << " type=" << d.type << " size=" << d.size << " depth=" << d.depth
      << " center_x=" << d.center_x;
  k << "\n";
  return k.str();
}

std::filesystem::path packing_cache_file(const Scenario& sc, const std::filesystem::path& dir) {
  char name[40];
  std::snprintf(name, sizeof name, "packing-%016llx.h5",
                static_cast<unsigned long long>(fnv1a64(packing_key(sc))));
  return dir / name;
}

namespace {

template <class T>
void hash_bytes(std::string& s, const std::vector<T>& v) {
  s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  s += '|';
}

// FNV-1a of everything a packing file holds, in the order it holds it: a byte flipped in a
// radius or a position moved 0.1 mm leaves a valid file, which only this tells apart.
std::string packing_checksum(const System& s, const ContactHistory& h) {
  std::string b;
  for (const auto* v : {&s.x, &s.v, &s.omega}) hash_bytes(b, *v);
  hash_bytes(b, s.radius);
  hash_bytes(b, s.type);
  hash_bytes(b, s.id);
  hash_bytes(b, h.a);
  hash_bytes(b, h.b);
  hash_bytes(b, h.xi);
  hash_bytes(b, h.wall_particle);
  hash_bytes(b, h.wall_index);
  hash_bytes(b, h.wall_xi);
  return fnv1a64_hex(b);
}

}  // namespace

void write_packing(const std::filesystem::path& path, const Packing& p, const Scenario& sc,
                   const Provenance& prov) {
  H5Writer w(path, prov);
  w.attribute("/", "content_checksum", packing_checksum(p.particles, p.history));
  write_system(w, "packing", p.particles, false);
  write_history(w, "packing/history", p.history);
  w.attribute("/", "packing_key", packing_key(sc));
  w.attribute("/", "surface", p.surface);
  w.attribute("/", "particles", static_cast<double>(p.particles.size()));
  w.commit();
}

Packing read_packing(const std::filesystem::path& path, const Scenario& sc) {
  const H5Reader r(path);
  if (!r.has("packing/x"))
    throw Error(path.string(),
                "not a granudrop packing (no /packing group; make one with `sim prepare`)");
  Packing p;
  const System raw = read_system(r, "packing", sc.materials(), path.string());
  p.history = read_history(r, "packing/history");
  if (r.has_attribute("/", "content_checksum") &&
      r.string_attribute("/", "content_checksum") != packing_checksum(raw, p.history))
    throw Error(path.string(), "damaged: its contents do not match their checksum");
  p.particles = sorted_by_id(raw);
  for (std::size_t i = 0; i < p.particles.size(); ++i)
    p.surface = std::max(p.surface, p.particles.x[i].y + p.particles.radius[i]);
  return p;
}

System system_from_packing(System s, const Scenario& sc) {
  for (std::size_t i = 0; i < s.size(); ++i)
    s.set_mass_from_density(i, sc.types[static_cast<std::size_t>(s.type[i])].density);
  return s;
}

Packing prepare_packing(const Scenario& sc, const PackingOptions& opt) {
  switch (sc.packing.method) {
    case PackingMethod::Lattice:
      return lattice_packing(sc);
    case PackingMethod::Particles:
      return explicit_packing(sc);
    case PackingMethod::File:
      return read_packing(sc.packing.file, sc);
    case PackingMethod::Pour:
      break;
  }
  const bool use_cache = sc.packing.cache && !opt.cache_dir.empty();
  const auto file = use_cache ? packing_cache_file(sc, opt.cache_dir) : std::filesystem::path();
  if (use_cache && std::filesystem::exists(file)) {
    // A damaged entry (truncated, flipped bytes, edited values) is prepared anew: the cache is
    // ours, and the run must not start from a packing that differs from what was prepared.
    try {
      const H5Reader r(file);
      if (r.has_attribute("/", "packing_key") &&
          r.string_attribute("/", "packing_key") == packing_key(sc)) {
        if (!r.has_attribute("/", "content_checksum"))
          throw Error(file.string(), "written before checksums, so it cannot be checked");
        Packing p = read_packing(file, sc);
        p.from_cache = true;
        return p;
      }
    } catch (const Error& e) {
      std::cerr << "sim: warning: packing cache " << e.what() << "; preparing it afresh\n";
    }
  }
  Packing p = Preparation(sc, opt.quiet).run();
  if (use_cache) {
    std::filesystem::create_directories(opt.cache_dir);
    Provenance prov;
    prov.tool = "sim";
    prov.version = std::string(gd::version());
    prov.command_line = "(packing cache)";
    prov.extra["scenario"] = sc.text;
    prov.extra["scenario_overrides"] = sc.overrides_text();
    write_packing(file, p, sc, prov);
    // Start from the file's contents, so a run that prepared the packing and one that read it
    // begin from identical bits.
    Packing q = read_packing(file, sc);
    return q;
  }
  return p;
}

}  // namespace gd::sim
