#pragma once
// Run files written directly (no simulation) for the renderer's tests: packings whose every
// bead position is known at every instant, so what the camera must show is known exactly.
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/h5_file.hpp"
#include "sim/io/snapshot.hpp"

namespace gd::sim::test {

struct FakeRun {
  double width = 0.1, height = 0.1, thickness = 0.01;  // box [m]
  double amplitude = 0, frequency = 10;                // vibration
  std::vector<double> radius;                          // [m], by id
  std::vector<std::int32_t> type;                      // 0 bulk, 1 droplet
  std::vector<double> times;
  std::vector<std::vector<double>> x, v;  // per snapshot, 3N
  std::string scenario() const {
    return "[run]\nduration = " + std::to_string(times.empty() ? 1.0 : times.back() + 1e-3) +
           "\n[box]\nwidth = " + std::to_string(width) + "\nheight = " + std::to_string(height) +
           "\nthickness = " + std::to_string(thickness) +
           "\n[vibration]\namplitude = " + std::to_string(amplitude) +
           "\nfrequency = " + std::to_string(frequency) +
           "\n[packing]\nmethod = \"lattice\"\nheight = " + std::to_string(0.5 * height) + "\n";
  }
};

inline void write_run(const std::filesystem::path& p, const FakeRun& r) {
  Provenance prov;
  prov.tool = "render-test";
  prov.extra["scenario"] = r.scenario();
  prov.extra["scenario_overrides"] = "";
  H5Writer w(p, prov);
  w.write("particles/radius", r.radius, "m");
  w.write("particles/type", r.type, "1");
  std::vector<std::int64_t> steps;
  for (std::size_t k = 0; k < r.times.size(); ++k) {
    const std::string g = snapshot_group(static_cast<long>(k));
    const auto n = static_cast<unsigned long long>(r.radius.size());
    w.write<double>(g + "/x", r.x[k], {n, 3}, "m");
    if (!r.v.empty()) w.write<double>(g + "/v", r.v[k], {n, 3}, "m/s");
    w.attribute(g, "time", r.times[k]);
    steps.push_back(static_cast<std::int64_t>(k));
  }
  w.write("snapshots/time", r.times, "s");
  w.write("snapshots/step", steps, "1");
  w.commit();
}

// Hard discs of diameter d placed at random without overlap (random sequential addition) in
// [x0, x1] × [y0, y1] up to an area fraction, as centres (x, y) [m].
inline std::vector<std::array<double, 2>> random_discs(double x0, double x1, double y0, double y1,
                                                       double d, double fraction,
                                                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  const auto n = static_cast<std::size_t>(fraction * (x1 - x0) * (y1 - y0) / (M_PI * d * d / 4));
  const int gw = static_cast<int>((x1 - x0) / d) + 1, gh = static_cast<int>((y1 - y0) / d) + 1;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(gw * gh));
  std::vector<std::array<double, 2>> out;
  for (std::size_t tries = 0; out.size() < n && tries < 60 * n; ++tries) {
    const double x = ux(rng), y = uy(rng);
    const int gx = static_cast<int>((x - x0) / d), gy = static_cast<int>((y - y0) / d);
    bool free = true;
    for (int j = std::max(0, gy - 1); free && j <= std::min(gh - 1, gy + 1); ++j)
      for (int i = std::max(0, gx - 1); free && i <= std::min(gw - 1, gx + 1); ++i)
        for (std::size_t q : grid[static_cast<std::size_t>(j * gw + i)])
          if (std::hypot(out[q][0] - x, out[q][1] - y) < d) {
            free = false;
            break;
          }
    if (!free) continue;
    grid[static_cast<std::size_t>(gy * gw + gx)].push_back(out.size());
    out.push_back({x, y});
  }
  return out;
}

}  // namespace gd::sim::test
