#include "sim/io/umf_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/gnuplot.hpp"
#include "core/progress.hpp"
#include "sim/gas/vans_gas.hpp"
#include "sim/scene/packing.hpp"
#include "sim/scene/simulation_builder.hpp"

namespace gd::sim {

namespace {

// Δp = p(y = 0) − p_out from the bottom row of cells, extrapolated linearly to the inlet.
double bed_pressure_drop(const VansGas& gas) {
  const GasGrid& g = gas.grid();
  const auto& p = gas.solver().p;
  double sum = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) {
      const double p0 = p[g.index(i, 0, k)], p1 = p[g.index(i, 1, k)];
      sum += p0 + 0.5 * (p0 - p1);
    }
  return gas.settings().density * sum / (g.nx * g.nz);
}

double dense_mean_eps(const VansGas& gas) {
  double s = 0;
  long n = 0;
  for (const double e : gas.solver().eps)
    if (e < 0.7) {
      s += e;
      ++n;
    }
  return n ? s / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

double bed_height(const System& s) {
  std::vector<double> top(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) top[i] = s.x[i].y + s.radius[i];
  if (top.empty()) return 0;
  const auto k = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(top.size() - 1));
  std::nth_element(top.begin(), top.begin() + k, top.end());
  return top[static_cast<std::size_t>(k)];
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

// Umf from the points: the plateau is the median Δp of the points within 10 % of the bed
// weight or above; the packed branch is fitted by least squares through the origin.
void find_umf(UmfResult& r) {
  r.umf = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> high;
  for (const auto& p : r.points)
    if (p.dp >= 0.9 * r.weight) high.push_back(p.dp);
  if (high.empty()) return;
  r.plateau = median(high);
  double s11 = 0, s12 = 0, s22 = 0, b1 = 0, b2 = 0;
  int n = 0;
  for (const auto& p : r.points) {
    if (!(p.dp < 0.8 * r.plateau)) continue;
    const double u = p.U, u2 = p.U * p.U;
    s11 += u * u;
    s12 += u * u2;
    s22 += u2 * u2;
    b1 += u * p.dp;
    b2 += u2 * p.dp;
    ++n;
  }
  if (n == 0) return;
  double a = 0, b = 0;
  const double det = s11 * s22 - s12 * s12;
  if (n >= 3 && std::abs(det) > 1e-12 * s11 * s22) {
    a = (b1 * s22 - b2 * s12) / det;
    b = (s11 * b2 - s12 * b1) / det;
  } else {
    a = b1 / s11;
  }
  // a U + b U² = plateau, the positive root nearest the packed points.
  if (std::abs(b) < 1e-12 * std::abs(a)) {
    r.umf = r.plateau / a;
  } else {
    const double disc = a * a + 4 * b * r.plateau;
    if (disc < 0) return;
    r.umf = (-a + std::sqrt(disc)) / (2 * b);
  }
}

UmfResult umf_sweep(const Scenario& sc_in, const UmfOptions& opt) {
  if (sc_in.gas.model != "vans")
    throw Error(sc_in.file + ": gas.model", "sim umf needs gas.model = \"vans\"");
  if (!(opt.u_max > opt.u_min && opt.u_min > 0 && opt.points >= 2))
    throw Error("sim umf", "need --u-max > --u-min > 0 and --points >= 2");
  Scenario sc = sc_in;
  sc.vibration = {};  // TABLE I's Umf is the static bed's
  Packing packing = prepare_packing(sc, {opt.cache_dir, opt.quiet});
  sc.gas.model = "vans";  // the sweep is of the gas, whatever the scenario runs with
  sc.gas.U = opt.u_max;
  Simulation sim = build_simulation(sc, system_from_packing(std::move(packing.particles), sc),
                                    std::move(packing.history));
  auto& gas = dynamic_cast<VansGas&>(sim.gas());
  UmfResult r;
  r.particles = sim.system().size();
  double weight = 0;
  for (const double m : sim.system().mass) weight += m * sc.g;
  r.weight = weight / (sc.box.width * sc.box.thickness);
  const long relax = std::max(2L, std::lround(opt.relax / sc.dt));
  const long chunk = gas.interval() * 10;
  Progress progress("sim umf", relax * opt.points, opt.quiet, "steps");
  for (int k = 0; k < opt.points; ++k) {
    const double U = opt.u_max - (opt.u_max - opt.u_min) * k / (opt.points - 1);
    gas.set_inlet_velocity(U);
    double dp = 0, eps = 0;
    long samples = 0;
    for (long done = 0; done < relax; done += chunk) {
      const long n = std::min(chunk, relax - done);
      sim.run(n);
      progress.advance(n);
      if (done + n > relax / 2) {
        dp += bed_pressure_drop(gas);
        eps += dense_mean_eps(gas);
        ++samples;
      }
    }
    UmfPoint p;
    p.U = U;
    p.dp = dp / static_cast<double>(samples);
    p.mean_eps = eps / static_cast<double>(samples);
    p.height = bed_height(sim.system());
    r.points.push_back(p);
  }
  progress.finish();
  find_umf(r);
  return r;
}

void write_umf_csv(const std::filesystem::path& path, const UmfResult& r, const Provenance& prov) {
  CsvWriter w(path, prov,
              {"U_m_s", "dp_Pa", "dp_over_weight", "mean_eps", "bed_height_m", "umf_m_s",
               "weight_Pa", "plateau_Pa"});
  for (const auto& p : r.points)
    w.row({p.U, p.dp, p.dp / r.weight, p.mean_eps, p.height, r.umf, r.weight, r.plateau});
  w.commit();
}

UmfResult read_umf_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(path.string(), "cannot read");
  UmfResult r;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line.rfind("U_m_s,dp_Pa,", 0) != 0) throw Error(path.string(), "not a sim umf table");
      header = true;
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 8)
      throw Error(path.string(), "a row with " + std::to_string(v.size()) + " columns, not 8");
    r.points.push_back({v[0], v[1], v[3], v[4]});
    r.umf = v[5];
    r.weight = v[6];
    r.plateau = v[7];
  }
  return r;
}

void plot_umf(const std::filesystem::path& png, const UmfResult& r, OutputSet* outputs) {
  std::vector<double> u, dp, w;
  for (const auto& p : r.points) {
    u.push_back(p.U);
    dp.push_back(p.dp);
    w.push_back(r.weight);
  }
  GnuplotFigure fig;
  fig.data("sweep", {u, dp, w});
  fig << "set xlabel 'superficial gas velocity U (m/s)'"
      << "set ylabel 'bed pressure drop (Pa)'"
      << "set key bottom right"
      << "set grid";
  std::ostringstream title;
  title.precision(4);
  title << "defluidization sweep: Umf = " << r.umf << " m/s";
  fig << "set title " + gnuplot_quote(title.str());
  if (std::isfinite(r.umf)) {
    std::ostringstream a;
    a << "set arrow from " << r.umf << ", graph 0 to " << r.umf << ", graph 1 nohead dt 2";
    fig << a.str();
  }
  fig << "plot $sweep using 1:2 with linespoints pt 7 title 'Δp(U)', "
         "$sweep using 1:3 with lines title 'bed weight / area'";
  fig.render_png(png, outputs);
}

}  // namespace gd::sim
