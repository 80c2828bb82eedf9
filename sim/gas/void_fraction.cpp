#include "sim/gas/void_fraction.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/error.hpp"
#include "core/suggest.hpp"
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

namespace {

constexpr std::size_t kMaxMarkers = 32;

// The markers seen one axis at a time: a sphere's 29 markers have only 9 distinct coordinates
// along each axis, so the face tests are done 9 times per axis instead of 29, and a cell's
// markers are those in all three of its axis sets, a bit mask intersection. In ascending
// order the coordinates that fall below a face are a prefix (x + r v rounds monotonically in
// v), so each axis set is a difference of two prefix masks.
struct MarkerAxes {
  // Padded with +inf, which falls below no face, for a fixed trip count the compiler unrolls.
  static constexpr std::size_t kMax = 12;
  std::array<std::array<double, kMax>, 3> value{};
  // prefix[d][k]: the markers whose axis-d coordinate is one of the k smallest.
  std::array<std::array<std::uint32_t, kMax + 1>, 3> prefix{};
  std::uint32_t all = 0;
  // sum[k]: w1 added k times from 0, the bits of adding one marker's share at a time.
  std::vector<double> sum;
};

const MarkerAxes& marker_axes() {
  static const MarkerAxes a = [] {
    const auto& mk = DividedVoidFraction::markers();
    if (mk.size() > kMaxMarkers) throw std::logic_error("void fraction: too many markers");
    MarkerAxes m;
    for (std::size_t d = 0; d < 3; ++d) {
      std::vector<double> v;
      for (const Vec3& p : mk) v.push_back(d == 0 ? p.x : d == 1 ? p.y : p.z);
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
      if (v.size() > MarkerAxes::kMax) throw std::logic_error("void fraction: too many markers");
      m.value[d].fill(std::numeric_limits<double>::infinity());
      std::copy(v.begin(), v.end(), m.value[d].begin());
      for (std::size_t k = 0; k < MarkerAxes::kMax; ++k) {
        std::uint32_t with = 0;
        for (std::size_t q = 0; q < mk.size(); ++q) {
          const double c = d == 0 ? mk[q].x : d == 1 ? mk[q].y : mk[q].z;
          if (k < v.size() && c == v[k]) with |= std::uint32_t{1} << q;
        }
        m.prefix[d][k + 1] = m.prefix[d][k] | with;
      }
    }
    m.all = m.prefix[0][MarkerAxes::kMax];
    const double w1 = 1.0 / static_cast<double>(mk.size());
    m.sum.assign(mk.size() + 1, 0.0);
    for (std::size_t k = 1; k < m.sum.size(); ++k) m.sum[k] = m.sum[k - 1] + w1;
    return m;
  }();
  return a;
}

}  // namespace

void DividedVoidFraction::weights(const System& s, const GasGrid& g, ParticleCells& out,
                                  int threads) const {
  const MarkerAxes& ax = marker_axes();
  const long n = static_cast<long>(s.size());
  out.stride = 8;
  out.count.assign(s.size(), 0);
  out.cell.resize(s.size() * 8);
  out.weight.resize(s.size() * 8);
  const int n3[3] = {g.nx, g.ny, g.nz};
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
    // then by one cell: two comparisons per axis instead of a floor. The wall clamps the
    // shift per axis, as it clamps the cell, folding the markers beyond it into the cell
    // they land in.
    std::uint32_t in[3][3];  // [axis][shift + 1]: the markers there
    for (std::size_t d = 0; d < 3; ++d) {
      const double lo = home[d] * g.h, hi = lo + g.h;
      int below_lo = 0, below_hi = 0;
      for (std::size_t k = 0; k < MarkerAxes::kMax; ++k) {
        const double p = xc[d] + r * ax.value[d][k];
        below_lo += p < lo;
        below_hi += p < hi;
      }
      const std::uint32_t plo = ax.prefix[d][static_cast<std::size_t>(below_lo)];
      const std::uint32_t phi = ax.prefix[d][static_cast<std::size_t>(below_hi)];
      in[d][0] = plo;
      in[d][1] = phi & ~plo;
      in[d][2] = ax.all & ~phi;
      if (home[d] == 0) {
        in[d][1] |= in[d][0];
        in[d][0] = 0;
      }
      if (home[d] == n3[d] - 1) {
        in[d][1] |= in[d][2];
        in[d][2] = 0;
      }
    }
    // A cell per non-empty intersection, at most 8 for a sphere smaller than a cell (the
    // scenario asks for cells of two diameters), listed in the order of their first marker as
    // one marker at a time would find them.
    struct Entry {
      int first;
      std::uint32_t cell, hits;
    };
    std::array<Entry, 27> e{};
    std::size_t used = 0;
    for (int a = 0; a < 3; ++a) {
      if (!in[0][a]) continue;
      for (int b = 0; b < 3; ++b) {
        const std::uint32_t ab = in[0][a] & in[1][b];
        if (!ab) continue;
        for (int c = 0; c < 3; ++c) {
          const std::uint32_t abc = ab & in[2][c];
          if (!abc) continue;
          Entry en{std::countr_zero(abc),
                   static_cast<std::uint32_t>(
                       g.index(home[0] + a - 1, home[1] + b - 1, home[2] + c - 1)),
                   static_cast<std::uint32_t>(std::popcount(abc))};
          std::size_t q = used++;
          for (; q > 0 && e[q - 1].first > en.first; --q) e[q] = e[q - 1];
          e[q] = en;
        }
      }
    }
    used = std::min<std::size_t>(used, 8);
    for (std::size_t q = 0; q < used; ++q) {
      out.cell[base + q] = e[q].cell;
      out.weight[base + q] = ax.sum[e[q].hits];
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

const std::vector<std::string>& void_fraction_names() {
  static const std::vector<std::string> names{"divided", "centre"};
  return names;
}

std::unique_ptr<VoidFractionModel> make_void_fraction(const std::string& name) {
  if (name == "divided") return std::make_unique<DividedVoidFraction>();
  if (name == "centre" || name == "center") return std::make_unique<CentreVoidFraction>();
  throw Error("gas.void_fraction", "unknown model \"" + name +
                                       "\" (known: " + quoted_names(void_fraction_names()) + ")");
}

VoidFractionResult void_fraction(const System& s, const GasGrid& g, const ParticleCells& pc,
                                 double alpha_min, std::vector<double>& eps,
                                 const Communicator& comm) {
  // A cell holds at most its own volume of solid (a few times over with overlaps).
  FixedSum sum(g.cells(), 4 * g.cell_volume(), "void fraction");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.ghost(i)) continue;
    const double vp = particle_volume(s.radius[i]);
    const std::size_t base = i * static_cast<std::size_t>(pc.stride);
    for (std::size_t q = 0; q < pc.count[i]; ++q)
      sum.add(pc.cell[base + q], pc.weight[base + q] * vp);
  }
  return void_fraction_from_solid(sum.total(comm), g, alpha_min, eps);
}

VoidFractionResult void_fraction_from_solid(const std::vector<double>& solid, const GasGrid& g,
                                            double alpha_min, std::vector<double>& eps) {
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
