// The droplet of a run, measured from its particles (the split search, bench/RESULTS.md): per
// snapshot every `--every` seconds, the droplet's centroid, width and height, its cap index (how
// far its outer thirds lead its centre third downwards: FIG. 1 (a)'s cap, > 0), the daughters of
// its contact graph (sim/render/droplet_components.hpp) and the bulk's period-averaged speed
// (displacement over one vibration period) below the droplet's centre against beside it: the
// immobilized zone (FIG. 1 (b), FIG. 2) is a "below" far slower than "beside".
//   bench_droplet_metrics RUN.h5 [--every 0.1] > metrics.csv
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "sim/io/snapshot.hpp"
#include "sim/render/droplet_components.hpp"

namespace {

using gd::sim::RunReader;

struct Box {
  double x0, x1, y0, y1;
  bool has(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// Mean speed [mm/s] over one period of the bulk beads in `box` (positions at k0, k1).
double mean_speed(const std::vector<double>& x0, const std::vector<double>& x1,
                  const std::vector<std::int32_t>& type, int bulk, const Box& box, double dt) {
  double s = 0;
  long n = 0;
  for (std::size_t i = 0; i < type.size(); ++i) {
    if (type[i] != bulk || !box.has(x0[3 * i], x0[3 * i + 1])) continue;
    const double dx = x1[3 * i] - x0[3 * i], dy = x1[3 * i + 1] - x0[3 * i + 1];
    s += std::hypot(dx, dy) / dt;
    ++n;
  }
  return n ? 1e3 * s / static_cast<double>(n) : NAN;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::cerr << "usage: bench_droplet_metrics RUN.h5 [--every SECONDS]\n";
    return 2;
  }
  double every = 0.1;
  for (int a = 2; a + 1 < argc; ++a)
    if (std::string(argv[a]) == "--every") every = std::atof(argv[a + 1]);
  const RunReader run(argv[1]);
  int droplet = 1, bulk = 0;
  for (std::size_t t = 0; t < run.types().size(); ++t) {
    if (run.types()[t].name == "droplet") droplet = static_cast<int>(t);
    if (run.types()[t].name == "bulk") bulk = static_cast<int>(t);
  }
  std::vector<std::int32_t> ids;
  for (std::size_t i = 0; i < run.particles(); ++i)
    if (run.type()[i] == droplet) ids.push_back(static_cast<std::int32_t>(i));
  const double period = 0.1;  // f = 10 Hz, the paper's and the split search's
  std::printf(
      "t_s,centroid_x_mm,centroid_y_mm,width_mm,height_mm,cap_mm,daughters,share1,share2,"
      "bulk_below_mm_s,bulk_beside_mm_s\n");
  double next = run.time(0);
  for (std::size_t k = 0; k < run.snapshots(); ++k) {
    if (run.time(k) + 1e-9 < next) continue;
    next = run.time(k) + every;
    const auto x = run.array(k, "x");
    std::vector<double> xs, ys;
    for (const auto i : ids) {
      xs.push_back(x[3 * static_cast<std::size_t>(i)]);
      ys.push_back(x[3 * static_cast<std::size_t>(i) + 1]);
    }
    const double cx = quantile(xs, 0.5), x05 = quantile(xs, 0.05), x95 = quantile(xs, 0.95);
    const double y05 = quantile(ys, 0.05), y95 = quantile(ys, 0.95);
    double sx = 0, sy = 0;
    for (std::size_t j = 0; j < xs.size(); ++j) sx += xs[j], sy += ys[j];
    const double mx = sx / static_cast<double>(xs.size()), my = sy / static_cast<double>(ys.size());
    // Cap index: the bottom (5th percentile of y) of the centre third minus that of the outer
    // thirds; positive when the edges lead downwards.
    const double w = x95 - x05;
    std::vector<double> centre, outer;
    for (std::size_t j = 0; j < xs.size(); ++j)
      (std::abs(xs[j] - cx) < w / 6 ? centre : outer).push_back(ys[j]);
    const double cap = quantile(centre, 0.05) - quantile(outer, 0.05);
    const auto dc = gd::sim::render::droplet_components(x, run.radius(), ids);
    // The bulk over the next period: below the centre third, down to 20 mm under the droplet's
    // bottom; beside, 20 mm to either side over the droplet's height.
    double below = NAN, beside = NAN;
    std::size_t k1 = k;
    while (k1 + 1 < run.snapshots() && run.time(k1) < run.time(k) + period - 1e-9) ++k1;
    if (k1 > k && std::abs(run.time(k1) - run.time(k) - period) < 1e-6) {
      const auto x1 = run.array(k1, "x");
      const double d = 0.020;
      below = mean_speed(x, x1, run.type(), bulk, {cx - w / 6, cx + w / 6, y05 - d, y05}, period);
      const double l = mean_speed(x, x1, run.type(), bulk, {x05 - d, x05, y05, y95}, period);
      const double r = mean_speed(x, x1, run.type(), bulk, {x95, x95 + d, y05, y95}, period);
      beside = 0.5 * (l + r);
    }
    std::printf("%.3f,%.2f,%.2f,%.2f,%.2f,%.2f,%d,%.3f,%.3f,%.2f,%.2f\n", run.time(k), 1e3 * mx,
                1e3 * my, 1e3 * w, 1e3 * (y95 - y05), 1e3 * cap, dc.daughters, dc.largest,
                dc.second, below, beside);
  }
  return 0;
} catch (const gd::Error& e) {
  std::cerr << "bench_droplet_metrics: error: " << e.what() << "\n";
  return 1;
}
