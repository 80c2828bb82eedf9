#pragma once
// The simulator's one grid type: nx × ny × nz cubic cells of edge h from the corner lo. The
// neighbour search bins particles in one (sim/dem/cell_verlet_search.cpp), the packing tests
// new sites against one (sim/scene/packing.cpp), and the gas grid is one with the staggered
// faces added (sim/gas/gas_grid.hpp).
//
// Two flat layouts: the gas's x-fastest index i + nx (j + ny k), which its snapshot arrays
// (nz, ny, nx) keep, and the particle bins' thin-axis-fastest k + nz (i + nx j), so that the
// few cells across a pseudo-2D bed's thickness sit together in memory.
#include <array>
#include <cmath>
#include <cstddef>

#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct UniformGrid {
  enum class Layout { XFastest, ThinZFastest };

  int nx = 0, ny = 0, nz = 0;
  double h = 0;  // cell edge [m]
  Vec3 lo{};     // corner of cell (0, 0, 0)
  Layout layout = Layout::XFastest;

  UniformGrid() = default;
  UniformGrid(std::array<int, 3> n, double edge, Vec3 corner = {}, Layout l = Layout::XFastest)
      : nx(n[0]), ny(n[1]), nz(n[2]), h(edge), lo(corner), layout(l), inv_h_(1.0 / edge) {}

  std::size_t cells() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const {
    if (layout == Layout::XFastest)
      return static_cast<std::size_t>(i) +
             static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * k);
    return static_cast<std::size_t>(k) +
           static_cast<std::size_t>(nz) * (i + static_cast<std::size_t>(nx) * j);
  }
  // (i, j, k) of a flat index.
  std::array<int, 3> coords(std::size_t c) const {
    const auto x = static_cast<std::size_t>(nx), y = static_cast<std::size_t>(ny),
               z = static_cast<std::size_t>(nz);
    if (layout == Layout::XFastest)
      return {static_cast<int>(c % x), static_cast<int>(c / x % y), static_cast<int>(c / (x * y))};
    return {static_cast<int>(c / z % x), static_cast<int>(c / (z * x)), static_cast<int>(c % z)};
  }
  // The cell along one axis of a coordinate u measured from lo: floor(u / h), clamped to
  // [0, n − 1] as a double, so a particle gone astray (or NaN) lands in an edge cell instead
  // of overflowing the cast.
  int axis_cell(double u, int n) const {
    const double c = std::floor(u * inv_h_);
    return c >= 0 ? (c < n ? static_cast<int>(c) : n - 1) : 0;
  }
  // The cell holding p (points on or beyond the faces go to the nearest cell).
  std::array<int, 3> cell_of(Vec3 p) const {
    return {axis_cell(p.x - lo.x, nx), axis_cell(p.y - lo.y, ny), axis_cell(p.z - lo.z, nz)};
  }
  std::size_t cell_index(Vec3 p) const {
    const auto c = cell_of(p);
    return index(c[0], c[1], c[2]);
  }
  Vec3 center(int i, int j, int k) const {
    return {lo.x + (i + 0.5) * h, lo.y + (j + 0.5) * h, lo.z + (k + 0.5) * h};
  }

 private:
  double inv_h_ = 0;
};

}  // namespace gd::sim
