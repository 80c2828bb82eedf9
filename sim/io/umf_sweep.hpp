#pragma once
// `sim umf`: the minimum fluidization velocity from a defluidization sweep, as TABLE I's is
// measured: the bed is fluidized at U_max, then U is stepped down to U_min; at each U the bed
// relaxes (no vibration) and the pressure drop across it is averaged. Above Umf, Δp carries
// the bed's weight (a plateau); below, it falls with U along the packed-bed branch. Umf is
// where a fit Δp = aU + bU² of the packed points (Δp < 0.8 × plateau) reaches the plateau.
#include <filesystem>
#include <vector>

#include "core/provenance.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim {

struct UmfOptions {
  double u_max = 1.6;  // [m/s] superficial
  double u_min = 0.4;  // [m/s]
  int points = 13;
  double relax = 0.1;  // [s] at each U; Δp is averaged over its second half
  std::filesystem::path cache_dir;
  bool quiet = false;
};

struct UmfPoint {
  double U = 0;         // [m/s]
  double dp = 0;        // bed pressure drop, inlet minus outlet [Pa]
  double mean_eps = 0;  // mean ε over the cells with ε < 0.7 (the packed bulk of the bed)
  double height = 0;    // bed height: 99th percentile of particle tops [m]
};

struct UmfResult {
  std::vector<UmfPoint> points;  // in sweep order (U decreasing)
  double weight = 0;             // bed weight per unit floor area [Pa]
  double plateau = 0;            // median Δp of the fluidized points [Pa]
  double umf = 0;                // [m/s]; NaN when the sweep did not reach both branches
  std::size_t particles = 0;
};

UmfResult umf_sweep(const Scenario& sc, const UmfOptions& opt);
// One row per U: U_m_s, dp_Pa, dp_over_weight, mean_eps, bed_height_m, and the sweep's result
// repeated on every row (umf_m_s, weight_Pa, plateau_Pa) so the table stands alone.
void write_umf_csv(const std::filesystem::path& path, const UmfResult& r, const Provenance& prov);
// Umf, plateau from the points and the weight (what umf_sweep does at its end).
void find_umf(UmfResult& r);
UmfResult read_umf_csv(const std::filesystem::path& path);
void plot_umf(const std::filesystem::path& png, const UmfResult& r, OutputSet* outputs = nullptr);

}  // namespace gd::sim
