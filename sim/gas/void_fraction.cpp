#include "sim/gas/void_fraction.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "sim/parallel/fixed_sum.hpp"

namespace gd::sim {

const std::vector<Vec3>& DividedVoidFraction::markers() {
  static const std::vector<Vec3> m = [] {
    std::vector<Vec3> v{{0, 0, 0}};
    const double c = std::numbers::sqrt2 / 2;
    for (const double r : {0.62392, 0.62392 + 0.293976}) {
      // Eight points at polar angles 45° and 135°, azimuths 45°, 135°, 225°, 315°.
      for (const double sz : {1.0, -1.0})
        for (const double sx : {1.0, -1.0})
          for (const double sy : {1.0, -1.0})
            v.push_back({r * c * c * sx * 1.0, r * c * c * sy, r * c * sz});
      for (const double s : {1.0, -1.0}) {
        v.push_back({r * s, 0, 0});
        v.push_back({0, r * s, 0});
        v.push_back({0, 0, r * s});
      }
    }
    return v;
  }();
  return m;
}

void DividedVoidFraction::weights(const System& s, const GasGrid& g, ParticleCells& out,
                                  int threads) const {
  const auto& mk = markers();
  const double w1 = 1.0 / static_cast<double>(mk.size());
  const long n = static_cast<long>(s.size());
  out.stride = 8;
  out.count.assign(s.size(), 0);
  out.cell.resize(s.size() * 8);
  out.weight.resize(s.size() * 8);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long i = 0; i < n; ++i) {
    const Vec3 x = s.x[static_cast<std::size_t>(i)];
    const double r = s.radius[static_cast<std::size_t>(i)];
    const auto home = g.cell_of(x);
    const std::size_t base = static_cast<std::size_t>(i) * 8;
    // A sphere wholly inside its cell puts all its volume there at once.
    bool inside = true;
    const double xc[3] = {x.x, x.y, x.z};
    for (std::size_t d = 0; d < 3; ++d) {
      const double lo = home[d] * g.h;
      if (xc[d] - r < lo || xc[d] + r > lo + g.h) inside = false;
    }
    if (inside) {
      out.count[static_cast<std::size_t>(i)] = 1;
      out.cell[base] = static_cast<std::uint32_t>(g.index(home[0], home[1], home[2]));
      out.weight[base] = 1.0;
      continue;
    }
    // A marker leaves the home cell only along the axes where the sphere crosses a face, and
    // then by one cell: two comparisons per axis instead of a floor.
    const double lo[3] = {home[0] * g.h, home[1] * g.h, home[2] * g.h};
    const int n3[3] = {g.nx, g.ny, g.nz};
    int used = 0;
    for (const Vec3& m : mk) {
      const double p[3] = {xc[0] + r * m.x, xc[1] + r * m.y, xc[2] + r * m.z};
      int c3[3];
      for (std::size_t d = 0; d < 3; ++d) {
        int c = home[d] + (p[d] >= lo[d] + g.h) - (p[d] < lo[d]);
        c3[d] = std::clamp(c, 0, n3[d] - 1);
      }
      const auto c = static_cast<std::uint32_t>(g.index(c3[0], c3[1], c3[2]));
      int q = 0;
      while (q < used && out.cell[base + static_cast<std::size_t>(q)] != c) ++q;
      if (q == used) {
        // A sphere smaller than a cell touches at most 8 cells.
        out.cell[base + static_cast<std::size_t>(q)] = c;
        out.weight[base + static_cast<std::size_t>(q)] = 0;
        ++used;
      }
      out.weight[base + static_cast<std::size_t>(q)] += w1;
    }
    out.count[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(used);
  }
}

void CentreVoidFraction::weights(const System& s, const GasGrid& g, ParticleCells& out,
                                 int threads) const {
  const long n = static_cast<long>(s.size());
  out.stride = 1;
  out.count.assign(s.size(), 1);
  out.cell.resize(s.size());
  out.weight.assign(s.size(), 1.0);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (long i = 0; i < n; ++i)
    out.cell[static_cast<std::size_t>(i)] =
        static_cast<std::uint32_t>(g.cell_index(s.x[static_cast<std::size_t>(i)]));
}

std::unique_ptr<VoidFractionModel> make_void_fraction(const std::string& name) {
  if (name == "divided") return std::make_unique<DividedVoidFraction>();
  if (name == "centre" || name == "center") return std::make_unique<CentreVoidFraction>();
  throw Error("gas.void_fraction", "unknown model \"" + name + "\" (divided, centre)");
}

VoidFractionResult void_fraction(const System& s, const GasGrid& g, const ParticleCells& pc,
                                 double alpha_min, std::vector<double>& eps,
                                 const Communicator& comm) {
  // A cell holds at most its own volume of solid (a few times over with overlaps).
  FixedSum sum(g.cells(), 4 * g.cell_volume(), "void fraction");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.ghost(i)) continue;
    const double vp = 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[i], 3);
    const std::size_t base = i * static_cast<std::size_t>(pc.stride);
    for (std::size_t q = 0; q < pc.count[i]; ++q)
      sum.add(pc.cell[base + q], pc.weight[base + q] * vp);
  }
  const std::vector<double> solid = sum.total(comm);
  VoidFractionResult res;
  eps.resize(g.cells());
  const double vc = g.cell_volume();
  for (std::size_t c = 0; c < g.cells(); ++c) {
    const double e = 1 - solid[c] / vc;
    if (e < alpha_min) {
      res.lost_volume += (alpha_min - e) * vc;
      ++res.floored_cells;
      eps[c] = alpha_min;
    } else {
      eps[c] = e;
    }
  }
  return res;
}

}  // namespace gd::sim
