#pragma once
// Snapshots in a run file (docs/architecture.md, Data currencies: Snapshot). Per snapshot k:
//   /snapshots/<k:06d>/x, v, omega      (N, 3) [m, m/s, rad/s], container frame
//   /snapshots/<k:06d>/coordination     (N) int32   particle–particle contacts
//   /snapshots/<k:06d>/fn               (N) [N]     Σ |F_n| over the particle's contacts
//   /snapshots/<k:06d>/contacts/pairs   (M, 2) int32 ids (b = −1 − wall index for walls), sorted
//   /snapshots/<k:06d>/contacts/fn      (M) [N]     normal force of each contact (optional)
//   /snapshots/<k:06d>/gas/eps, p          (nz, ny, nx) void fraction, gauge pressure [Pa]
//   /snapshots/<k:06d>/gas/superficial_velocity (nz, ny, nx, 3) ε·u_f [m/s] (cell centres)
//   /snapshots/<k:06d>/gas/drag             (N, 3) [N]  drag on each particle
//   (gas/ only with gas.model = "vans"; the grid is /gas_grid's attributes, sim/io/xdmf.hpp)
//   attributes: time [s], step, container_displacement [m] (δ(t); lab frame y = y + δ),
//   container_velocity [m/s] (δ̇(t); lab frame v_y = v_y + δ̇)
// Arrays are in id order (row i is particle i in every snapshot); float32 unless
// output.double_precision. The per-run constants are in /particles/{radius, type}.
#include <string>
#include <vector>

#include "core/h5_file.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/dem/contact_model.hpp"

namespace gd::sim {

// Dataset names of the particle constants, shared by the writers (segments, run.h5) and readers.
inline constexpr const char* kParticleRadius = "particles/radius";
inline constexpr const char* kParticleMass = "particles/mass";
inline constexpr const char* kParticleType = "particles/type";
inline constexpr const char* kTypeDiameter = "types/diameter";
inline constexpr const char* kTypeDensity = "types/density";
inline constexpr const char* kAttrTypeNames = "names";  // on particles/type: "bulk,droplet"
// The run file's index of its snapshots (time [s] and step of each), and the state it ends in.
inline constexpr const char* kSnapshotTimes = "snapshots/time";
inline constexpr const char* kSnapshotSteps = "snapshots/step";
inline constexpr const char* kRestartPositions = "restart/state/x";

struct SnapshotOptions {
  bool contacts = false;
  bool double_precision = false;
};

std::string snapshot_group(long index);
// Per particle (indexed by id): radius, mass, type; per type: diameter, density, and the names.
// `g`: the state gathered on rank 0 (Simulation::gather), which alone writes.
void write_particle_constants(H5Writer& w, const Simulation& sim, const GatheredState& g);
// `g` gathered with the stats of the step.
void write_snapshot(H5Writer& w, long index, const Simulation& sim, const GatheredState& g,
                    const SnapshotOptions& opt);

// Reading a run file (tests, `sim render`).
class RunReader {
 public:
  explicit RunReader(const std::filesystem::path& path);
  std::size_t snapshots() const { return time_.size(); }
  std::size_t particles() const { return radius_.size(); }
  double time(std::size_t k) const { return time_[k]; }
  long step(std::size_t k) const { return step_[k]; }
  const std::vector<double>& radius() const { return radius_; }
  const std::vector<std::int32_t>& type() const { return type_; }
  struct TypeInfo {
    std::string name;
    double diameter = 0, density = 0;  // [m], [kg/m³]
  };
  // Indexed by type(); empty for run files written before the types table.
  const std::vector<TypeInfo>& types() const { return types_; }
  // (N × 3) flattened, converted to double.
  std::vector<double> array(std::size_t k, const std::string& name) const;
  std::vector<std::int32_t> coordination(std::size_t k) const;
  bool has(const std::string& name) const { return r_.has(name); }
  std::string scenario() const;
  std::vector<std::string> scenario_overrides() const;
  const H5Reader& h5() const { return r_; }

 private:
  H5Reader r_;
  std::vector<double> time_, radius_;
  std::vector<long> step_;
  std::vector<std::int32_t> type_;
  std::vector<TypeInfo> types_;
};

}  // namespace gd::sim
