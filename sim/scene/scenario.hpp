#pragma once
// A scenario: every parameter of a run, read from TOML (sim/scene/presets/*.toml are examples,
// README `## sim` lists the keys). Defaults are the paper's simulation (II.B, TABLE I): a
// 400 × 600 × 10 mm box vibrated at A = 1 mm, f = 10 Hz, a 480 mm bed of bulk particles with
// a 50 × 50 mm droplet whose bottom edge lies 50 mm below the surface.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/coupled/simulation.hpp"
#include "sim/dem/materials.hpp"
#include "sim/dem/walls.hpp"
#include "sim/gas/gas_settings.hpp"

namespace gd::sim {

enum class PackingMethod {
  Pour,       // II.B.2: pour, cut the droplet cuboid, fill it, top up flat
  Lattice,    // a jittered lattice of bulk particles filling the bed height, not settled
  Particles,  // the [[particles]] list of the scenario
  File        // particles (and contact history) from an HDF5 packing or run file
};

struct PackingSpec {
  PackingMethod method = PackingMethod::Pour;
  double height = 0.480;  // bed height [m]
  int bulk_type = 0;
  bool cache = true;              // reuse a prepared packing with the same parameters
  std::string cache_dir;          // "" = the CLI's default
  double settle_speed = 0.01;     // a stage has settled when no particle moves faster [m/s]
  double max_settle_time = 3;     // per stage [s]
  double lattice_spacing = 1.15;  // pour start: lattice spacing / diameter
  double lattice_jitter = 0.07;   // pour start: jitter / diameter (each axis, ±)
  double lattice_speed = 0.05;    // pour start: random initial speed per axis, ± [m/s]
  std::filesystem::path file;     // method = File
};

struct DropletSpec {
  bool enabled = true;
  int type = 1;
  double size = 0.050;   // D [m]
  double depth = 0.050;  // bottom edge below the bed surface [m]
  double center_x = 0;   // [m]; set from the box width when absent
};

struct ExplicitParticle {
  int type = 0;
  double diameter = 0;
  std::array<double, 3> position{}, velocity{}, angular_velocity{};
};

struct OutputSpec {
  long snapshot_every = 2000;     // steps (scenario key: snapshot_interval [s])
  long checkpoint_every = 50000;  // steps (checkpoint_interval [s]); 0 = only on signals
  bool contacts = false;          // also the contact list with normal forces
  bool double_precision = false;  // snapshot arrays as float64 instead of float32
};

// gas.Umf = "measure": the defluidization sweep run on the scenario's own packing before the run
// ([umf] keys; the defaults are `sim umf`'s, sim/io/umf_sweep.hpp), its result cached beside the
// packing (sim/io/umf_cache.hpp).
struct UmfSpec {
  bool measure = false;
  double u_max = 1.6;  // [m/s]
  double u_min = 0.4;  // [m/s]
  int points = 13;
  double relax = 0.1;  // [s] per velocity
  // How a numeric gas.Umf came about: "given" (by hand), or "measured" / "cached" when `sim run`
  // resolved "measure" and recorded the value as --set overrides of the run.
  std::string source = "given";
};

struct Scenario {
  std::string file;                    // where it came from (for errors)
  std::string text;                    // the scenario file as given, stored in outputs
  std::vector<std::string> overrides;  // the --set assignments applied to it, in order
  // The overrides one per line (stored beside the text).
  std::string overrides_text() const;
  std::vector<ParticleType> types;
  int wall_type = 0;
  Mixing mixing = Mixing::Min;
  std::vector<PairOverride> pair_overrides;
  double rayleigh_fraction = 0.2;
  Box box{0.400, 0.600, 0.010};
  bool lid = true;
  double g = 9.81;
  Vibration vibration{0.001, 10.0, 0.0};
  double dt = 1e-5;
  double duration = 15.0;  // [s]
  long steps = 0;          // duration / dt
  double skin = 0;         // [m]
  // contact.history_reset (docs/contact-history.md)
  HistoryReset history_reset = HistoryReset::Separation;
  std::string contact_model = "hertz_mindlin";  // contact.model (sim/dem/dem_factory.hpp)
  std::string tangential_model = "history";     // contact.tangential
  LawParameters law;  // contact.characteristic_velocity, contact.tangential_damping
  std::string neighbor_search = "cell_verlet";  // neighbor.search
  std::uint64_t seed = 1;
  std::string gas_model = "none";  // = gas.model
  GasSettings gas;
  UmfSpec umf;
  PackingSpec packing;
  DropletSpec droplet;
  std::vector<ExplicitParticle> particles;
  OutputSpec output;

  Materials materials() const;
  DemSettings dem_settings() const;
  WallSet walls() const { return WallSet::box(box, lid); }
};

// Parses and validates; every problem is a gd::Error `file: key: reason`.
Scenario load_scenario(const std::filesystem::path& path,
                       const std::vector<std::string>& overrides = {});
Scenario parse_scenario(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides = {});
// Scenario::overrides_text() back to the list.
std::vector<std::string> split_overrides(const std::string& text);

}  // namespace gd::sim
