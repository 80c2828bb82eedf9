#pragma once
// Gas set-ups shared by the gas tests: frozen lattice beds whose void fraction is uniform
// cell by cell, and a coupling context for calling VansGas without a DEM loop.
#include <cmath>
#include <numbers>

#include "sim/dem/system.hpp"
#include "sim/gas/gas_coupling.hpp"
#include "sim/gas/gas_settings.hpp"

namespace gd::sim::test {

// m³ particles per cell on a cubic lattice of spacing h/m, filling cells [0, bed_cells) in y:
// every bed cell has ε = 1 − m³ V_p / h³ exactly.
inline System lattice_bed(const Box& box, double h, int m, double d, int bed_cells,
                          double density = 2500) {
  System s;
  const double a = h / m;
  const int nx = static_cast<int>(std::lround(box.width / a));
  const int nz = static_cast<int>(std::lround(box.thickness / a));
  const int ny = bed_cells * m;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        s.add({(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a}, d / 2, density, 0);
  return s;
}

// The diameter that gives void fraction eps on an m-per-cell-edge lattice.
inline double diameter_for(double eps, double h, int m) {
  const double a = h / m;
  return std::cbrt(6 * (1 - eps) * a * a * a / std::numbers::pi);
}

inline CouplingContext context(const Box& box, double t, double interval) {
  CouplingContext c;
  c.time = t;
  c.interval = interval;
  c.dem_dt = 1e-5;
  c.box = box;
  c.g_eff = {0, -9.81, 0};
  return c;
}

inline GasSettings vans(double U, double h = 0.005) {
  GasSettings g;
  g.model = "vans";
  g.U = U;
  g.cell_size = h;
  return g;
}

}  // namespace gd::sim::test
