#pragma once
// The gas grid: the simulator's UniformGrid (sim/dem/uniform_grid.hpp) of nx × ny × nz cubic
// cells of edge h covering the container [0,W]×[0,H]×[0,T] (box frame, y up). Cell (i,j,k)
// spans [i h, (i+1) h) × … and has the flat index i + nx (j + ny k). The staggered (MAC) velocity
// components live on the faces normal to their direction (docs/gas-solver.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "sim/dem/uniform_grid.hpp"

namespace gd::sim {

struct GasGrid : UniformGrid {
  GasGrid() = default;
  GasGrid(std::array<int, 3> n, double edge) : UniformGrid(n, edge) {}

  double cell_volume() const { return h * h * h; }
  double face_area() const { return h * h; }

  // Face counts of the staggered components: direction d has n_d + 1 faces along d.
  std::array<int, 3> face_dims(int d) const {
    std::array<int, 3> n{nx, ny, nz};
    ++n[static_cast<std::size_t>(d)];
    return n;
  }
  std::size_t faces(int d) const {
    const auto n = face_dims(d);
    return static_cast<std::size_t>(n[0]) * n[1] * n[2];
  }
  std::size_t face_index(int d, int i, int j, int k) const {
    const auto n = face_dims(d);
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) * (j + static_cast<std::size_t>(n[1]) * k);
  }
};

// A grid of cells of edge h covering a box of the given extent exactly, or nullopt-like
// zero dims when the extent is not a whole number of cells (within 1e-6 of a cell).
inline GasGrid grid_covering(double width, double height, double thickness, double h) {
  const auto count = [h](double L) {
    const double n = L / h;
    const double r = std::round(n);
    return (r >= 1 && std::abs(n - r) <= 1e-6 * std::max(1.0, r)) ? static_cast<int>(r) : 0;
  };
  return GasGrid({count(width), count(height), count(thickness)}, h);
}

}  // namespace gd::sim
