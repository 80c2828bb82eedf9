#pragma once
// The initial packing (II.B.2): bulk particles poured into the box to a random packing of the
// bed height; a D × D cuboid (full thickness) cut out at the droplet's position and filled with
// droplet particles; bulk particles added on top to a flat surface at the bed height. Built
// once per set of parameters and cached in HDF5, so later runs start from it.
//
// How each step is done (the paper names the steps, not the procedure):
//  1. pour: a jittered simple-cubic lattice of bulk particles (spacing 1.15 d, jitter ±0.07 d,
//     random velocities ±5 cm/s — all settable) tall enough for the bed falls and settles under
//     gravity in the lid-less box; particles reaching above the bed height are removed
//     (repeated with more particles if the bed came out too low);
//  2. cut: bulk particles whose centres lie in the droplet's column (its x range, from its
//     bottom edge up) are removed; the remaining bulk is frozen in place — the retaining walls
//     of the experiment (II.A) — while droplet particles are poured into the column, settle,
//     and those above the cuboid's top are removed;
//  3. top up: bulk particles are poured into the column above the droplet, settle, and all
//     particles above the bed height are removed;
//  4. everything is released and settles once more; the surface is trimmed flat again and
//     all velocities are zeroed. The contact histories of the settled packing are kept.
// "Settled" means no particle moves faster than packing.settle_speed (or the stage's
// packing.max_settle_time is up).
#include <filesystem>
#include <string>

#include "sim/dem/contact_history.hpp"
#include "sim/dem/system.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

struct Packing {
  System particles;        // at rest, in id order (ids dense)
  ContactHistory history;  // tangential histories of the resting contacts
  double surface = 0;      // highest particle top [m]
  bool from_cache = false;
};

struct PackingOptions {
  std::filesystem::path cache_dir;  // where prepared packings are kept ("" = no cache)
  bool quiet = false;
};

// The packing the scenario starts from (any method), validated. Pour packings come from the
// cache when one with the same parameters exists.
Packing prepare_packing(const Scenario& sc, const PackingOptions& opt);
// The canonical text of every parameter a pour packing depends on; its hash names the cache
// file and the text itself is stored in it (and compared) to rule out collisions.
std::string packing_key(const Scenario& sc);
std::filesystem::path packing_cache_file(const Scenario& sc, const std::filesystem::path& dir);

// A packing file as `sim prepare` writes it (packing group + attributes).
void write_packing(const std::filesystem::path& path, const Packing& p, const Scenario& sc,
                   const Provenance& prov);
Packing read_packing(const std::filesystem::path& path, const Scenario& sc);

// The per-run System from a packing (masses from the scenario's densities).
System system_from_packing(System particles, const Scenario& sc);

}  // namespace gd::sim
