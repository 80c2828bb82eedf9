#pragma once
// The gas grid: nx × ny × nz cubic cells of edge h covering the container [0,W]×[0,H]×[0,T]
// (box frame, y up). Cell (i,j,k) spans [i h, (i+1) h) × … and has the flat index
// i + nx (j + ny k). The staggered (MAC) velocity components live on the faces normal to
// their direction (docs/gas-solver.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct GasGrid {
  int nx = 0, ny = 0, nz = 0;
  double h = 0;  // cell edge [m]

  std::size_t cells() const { return static_cast<std::size_t>(nx) * ny * nz; }
  double cell_volume() const { return h * h * h; }
  double face_area() const { return h * h; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * k);
  }
  // The cell holding p (points on or beyond the box faces go to the nearest cell).
  std::array<int, 3> cell_of(Vec3 p) const {
    const auto c = [this](double v, int n) {
      return std::clamp(static_cast<int>(std::floor(v / h)), 0, n - 1);
    };
    return {c(p.x, nx), c(p.y, ny), c(p.z, nz)};
  }
  std::size_t cell_index(Vec3 p) const {
    const auto c = cell_of(p);
    return index(c[0], c[1], c[2]);
  }
  Vec3 center(int i, int j, int k) const { return {(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h}; }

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
  return GasGrid{count(width), count(height), count(thickness), h};
}

}  // namespace gd::sim
