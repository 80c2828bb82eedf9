#include "sim/dem/cell_verlet_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "sim/dem/uniform_grid.hpp"

namespace gd::sim {

namespace {

// The bins: thin axis (z) fastest, then x, vertical (y) slowest.
using Grid = UniformGrid;

// Cells of edge ≥ `cell` over [lo, hi]; coarsened where there would be more than a few cells
// per particle (a few particles in a large box, where the per-build cell sweep would dominate).
// `particles` is the count over all ranks, so every rank picks the same grid.
Grid make_grid(Vec3 lo, Vec3 hi, double cell, double particles) {
  const double max_cells = 4.0 * particles + 1000.0;
  for (;;) {
    const auto cells = [&](double a, double b) {
      return std::max(1.0, std::floor((b - a) / cell) + 1.0);
    };
    const double cx = cells(lo.x, hi.x), cy = cells(lo.y, hi.y), cz = cells(lo.z, hi.z);
    if (cx * cy * cz <= max_cells)
      return Grid({static_cast<int>(cx), static_cast<int>(cy), static_cast<int>(cz)}, cell, lo,
                  Grid::Layout::ThinZFastest);
    cell *= 1.26;
  }
}

// The container box, or without one the particles' extent over all ranks.
Grid fit_grid(const System& s, const Box& box, const Communicator& comm, double cell) {
  std::int64_t owned = 0;
  for (std::size_t i = 0; i < s.size(); ++i) owned += !s.ghost(i);
  const auto particles = static_cast<double>(comm.sum(owned));
  if (box.width > 0 && box.height > 0 && box.thickness > 0)
    return make_grid({0, 0, 0}, {box.width, box.height, box.thickness}, cell, particles);
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  for (const auto& p : s.x) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  lo = {-comm.max(-lo.x), -comm.max(-lo.y), -comm.max(-lo.z)};
  hi = {comm.max(hi.x), comm.max(hi.y), comm.max(hi.z)};
  return make_grid(lo, hi, cell, particles);
}

// The 13 forward neighbor cells of the half stencil (higher linear index), as (dx, dy, dz).
std::array<std::array<int, 3>, 13> half_stencil() {
  std::array<std::array<int, 3>, 13> st{};
  int k = 0;
  for (int dy = 0; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dz = -1; dz <= 1; ++dz) {
        const bool forward = dy > 0 || (dy == 0 && dx > 0) || (dy == 0 && dx == 0 && dz > 0);
        if (forward) st[static_cast<std::size_t>(k++)] = {dx, dy, dz};
      }
  return st;
}

}  // namespace

bool CellVerletSearch::needs_rebuild(const System& s, const NeighborList& nl, int threads) const {
  const double limit = 0.25 * skin_ * skin_;
  // One all-reduce per step: a rank whose list is not built for its particles votes +∞.
  double worst = 0;
  if (nl.built_for(s)) {
    const auto n = static_cast<long>(s.size());
#pragma omp parallel for schedule(static) reduction(max \
                                                    : worst) num_threads(threads) if (threads > 1)
    for (long i = 0; i < n; ++i) worst = std::max(worst, norm2(s.x[i] - nl.x_ref[i]));
  } else {
    worst = std::numeric_limits<double>::infinity();
  }
  // The maximum is exact, so every rank takes the same decision as one rank would.
  return comm_.max(worst) > limit;
}

void CellVerletSearch::build(System& s, const WallSet& walls, const ContactHistory& history,
                             NeighborList& nl, int threads) {
  const std::size_t n = s.size();
  nl.skin = skin_;
  ++nl.builds;
  double r_max = 0;
  for (double r : s.radius) r_max = std::max(r_max, r);
  r_max = comm_.max(r_max);
  // Collective: every rank takes part in the grid's reductions, even one without particles.
  const Grid g = fit_grid(s, box_, comm_, 2 * r_max + skin_);
  if (n == 0) {
    nl.offset.assign(1, 0);
    nl.wall_offset.assign(1, 0);
    nl.partner.clear();
    nl.history.clear();
    nl.wall_index.clear();
    nl.wall_history.clear();
    nl.x_ref.clear();
    nl.build_transposed(0);
    return;
  }
  const auto n_cells = static_cast<int>(g.cells());

  // Bin and sort by (cell, id): a counting sort by cell, then each cell by id.
  cell_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(n_cells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_[i] = static_cast<std::int32_t>(g.cell_index(s.x[i]));
    ++cell_start_[static_cast<std::size_t>(cell_[i]) + 1];
  }
  for (int c = 0; c < n_cells; ++c)
    cell_start_[static_cast<std::size_t>(c) + 1] += cell_start_[static_cast<std::size_t>(c)];
  order_.resize(n);
  {
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_[i])]++)] =
          static_cast<std::int32_t>(i);
  }
  for (std::size_t c = 0; c < static_cast<std::size_t>(n_cells); ++c)
    if (cell_start_[c + 1] - cell_start_[c] > 1)
      std::sort(order_.begin() + cell_start_[c], order_.begin() + cell_start_[c + 1],
                [&](std::int32_t p, std::int32_t q) {
                  return s.id[static_cast<std::size_t>(p)] < s.id[static_cast<std::size_t>(q)];
                });
  s.permute(order_);
  for (std::size_t c = 0; c < static_cast<std::size_t>(n_cells); ++c)
    for (auto p = cell_start_[c]; p < cell_start_[c + 1]; ++p)
      cell_[static_cast<std::size_t>(p)] = static_cast<std::int32_t>(c);
  nl.x_ref = s.x;

  const auto stencil = half_stencil();
  // Visits the candidates of owner i in a fixed order: own cell (j > i), then the stencil.
  const auto for_candidates = [&](std::size_t i, auto&& emit) {
    const int c = cell_[i];
    const auto [ix, iy, iz] = g.coords(static_cast<std::size_t>(c));
    const Vec3 xi = s.x[i];
    const double ri = s.radius[i] + skin_;
    const bool gi = s.ghost(i);
    const auto test = [&](std::int32_t j) {
      if (gi && s.ghost(static_cast<std::size_t>(j))) return;
      const double cut = ri + s.radius[static_cast<std::size_t>(j)];
      if (norm2(xi - s.x[static_cast<std::size_t>(j)]) < cut * cut) emit(j);
    };
    for (auto j = static_cast<std::int32_t>(i) + 1;
         j < cell_start_[static_cast<std::size_t>(c) + 1]; ++j)
      test(j);
    for (const auto& d : stencil) {
      const int jx = ix + d[0], jy = iy + d[1], jz = iz + d[2];
      if (jx < 0 || jx >= g.nx || jy < 0 || jy >= g.ny || jz < 0 || jz >= g.nz) continue;
      const auto cj = static_cast<std::size_t>(g.index(jx, jy, jz));
      for (auto j = cell_start_[cj]; j < cell_start_[cj + 1]; ++j) test(j);
    }
  };

  const auto ln = static_cast<long>(n);
  nl.offset.assign(n + 1, 0);
  nl.wall_offset.assign(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (threads > 1)
  for (long i = 0; i < ln; ++i) {
    int count = 0;
    for_candidates(static_cast<std::size_t>(i), [&](std::int32_t) { ++count; });
    nl.offset[static_cast<std::size_t>(i) + 1] = count;
    int wc = 0;
    for (const auto& w : walls.walls())
      if (!s.ghost(static_cast<std::size_t>(i)) &&
          w.distance(s.x[static_cast<std::size_t>(i)]) <
              s.radius[static_cast<std::size_t>(i)] + skin_)
        ++wc;
    nl.wall_offset[static_cast<std::size_t>(i) + 1] = wc;
  }
  for (std::size_t i = 0; i < n; ++i) {
    nl.offset[i + 1] += nl.offset[i];
    nl.wall_offset[i + 1] += nl.wall_offset[i];
  }
  nl.partner.resize(static_cast<std::size_t>(nl.offset[n]));
  nl.history.resize(nl.partner.size());
  nl.wall_index.resize(static_cast<std::size_t>(nl.wall_offset[n]));
  nl.wall_history.resize(nl.wall_index.size());

  std::int32_t id_end = 0;
  for (auto id : s.id) id_end = std::max(id_end, id + 1);
  const HistoryLookup lookup(history, static_cast<std::size_t>(id_end));
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (threads > 1)
  for (long li = 0; li < ln; ++li) {
    const auto i = static_cast<std::size_t>(li);
    auto k = static_cast<std::size_t>(nl.offset[i]);
    for_candidates(i, [&](std::int32_t j) {
      nl.partner[k] = j;
      nl.history[k] =
          history.empty() ? Vec3{} : lookup.pair(s.id[i], s.id[static_cast<std::size_t>(j)]);
      ++k;
    });
    auto kw = static_cast<std::size_t>(nl.wall_offset[i]);
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (!s.ghost(i) && walls[w].distance(s.x[i]) < s.radius[i] + skin_) {
        nl.wall_index[kw] = static_cast<std::int32_t>(w);
        nl.wall_history[kw] =
            history.empty() ? Vec3{} : lookup.wall(s.id[i], static_cast<std::int32_t>(w));
        ++kw;
      }
  }
  nl.build_transposed(n);
}

}  // namespace gd::sim
