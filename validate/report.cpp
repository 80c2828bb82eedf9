#include "validate/report.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/calibration.hpp"
#include "core/checked_file.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/gnuplot.hpp"
#include "core/json_writer.hpp"
#include "core/png_codec.hpp"
#include "tracking/track_names.hpp"
#include "validate/tolerances.hpp"

namespace gd::validate {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kSimColour = "#1f77b4";
constexpr const char* kExpColour = "#d62728";

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string fmt(double v, int prec = 3) {
  return std::isfinite(v) ? format_fixed(v, prec) : "–";
}

// A figure with its unit: "0.833" for a ratio (unit "1"), "n/a" with no unit when there is none.
std::string with_unit(double v, const std::string& unit) {
  if (!std::isfinite(v)) return "n/a";
  return unit.empty() || unit == "1" ? fmt(v) : fmt(v) + " " + unit;
}

// What one side is, in words: its repetitions and where their footage came from. Footage
// with `sim render`'s calibration sidecar beside it is simulated footage; a side called
// "experiment" may well be a second simulated repetition (make demo compares two).
std::string side_description(const Side& s) {
  int simulated = 0, footage = 0;
  for (const auto& r : s.reps) {
    if (r.footage.empty()) continue;
    ++footage;
    std::error_code ec;
    simulated += fs::exists(calibration_sidecar(r.footage), ec);
  }
  std::string d = std::to_string(s.reps.size()) + " repetition" + (s.reps.size() == 1 ? "" : "s");
  if (footage == 0) return d + " (track outputs; their footage is not at hand)";
  if (simulated == footage)
    return d + ", simulated footage (each clip has sim render's calibration sidecar)";
  if (simulated == 0)
    return d + ", footage without a simulator's sidecar (a camera's, or converted)";
  return d + ", " + std::to_string(simulated) + " of them simulated footage (sim render's sidecar)";
}

void render_both(const GnuplotFigure& g, const fs::path& dir, const std::string& stem) {
  g.render_png(dir / "plots" / (stem + ".png"));
  g.render_svg(dir / "plots" / (stem + ".svg"));
}

void plot_trajectories(const fs::path& dir, const Comparison& c) {
  GnuplotFigure g(900, 700);
  std::string plot = "plot ";
  bool first = true;
  auto add = [&](const std::string& s) {
    plot += (first ? "" : ", ") + s;
    first = false;
  };
  for (int side = 0; side < 2; ++side) {
    const SideCurves& s = side ? c.exp : c.sim;
    const std::string name = side ? "experiment" : "simulation";
    const std::string col = side ? kExpColour : kSimColour;
    for (std::size_t r = 0; r < s.reps.size() && s.reps.size() > 1; ++r) {
      const std::string b = name + std::to_string(r);
      g.data(b + "l", {s.reps[r].lx, s.reps[r].ly});
      g.data(b + "r", {s.reps[r].rx, s.reps[r].ry});
      add("$" + b + "l using 1:2 with lines lw 0.6 lc rgb '" + col + "' dt 3 notitle");
      add("$" + b + "r using 1:2 with lines lw 0.6 lc rgb '" + col + "' dt 3 notitle");
    }
    g.data(name + "L", {s.lx, s.ly});
    g.data(name + "R", {s.rx, s.ry});
    add("$" + name + "L using 1:2 with lines lw 2.5 lc rgb '" + col + "' title '" + name +
        " (mean, left and right edges)'");
    add("$" + name + "R using 1:2 with lines lw 2.5 lc rgb '" + col + "' notitle");
  }
  g << "set xlabel 'x from the initial droplet [mm]'"
    << "set ylabel 'depth below the initial droplet [mm]'"
    << "set yrange [*:*] reverse"
    << "set size ratio -1"
    << "set grid"
    << "set key top center"
    << "set title 'leading-edge trajectories at common times'" << plot;
  render_both(g, dir, "trajectories");
}

// The sides with an alpha(y_h) curve: both of a comparison, or the one case of --paper alone.
struct AlphaSide {
  const SideCurves* curves;
  std::string name;
  bool experiment;
};
std::vector<AlphaSide> alpha_sides(const Comparison* c, const SideCurves* only) {
  std::vector<AlphaSide> out;
  if (c) {
    out = {{&c->sim, "simulation", false}, {&c->exp, "experiment", true}};
  } else if (only) {
    out = {{only, "case", false}};
  }
  std::erase_if(out, [](const AlphaSide& a) { return a.curves->alpha.y_mm.empty(); });
  return out;
}

void plot_alpha(const fs::path& dir, const Comparison* c, const SideCurves* only) {
  GnuplotFigure g(900, 600);
  std::string plot = "plot ";
  bool first = true;
  auto add = [&](const std::string& s) {
    plot += (first ? "" : ", ") + s;
    first = false;
  };
  for (const AlphaSide& a : alpha_sides(c, only)) {
    const SideCurves* s = a.curves;
    const std::string& name = a.name;
    const std::string col = a.experiment ? kExpColour : kSimColour;
    std::vector<double> lo, hi;
    for (std::size_t i = 0; i < s->alpha.y_mm.size(); ++i) {
      const double sd = std::isfinite(s->alpha.std_deg[i]) ? s->alpha.std_deg[i] : 0.0;
      lo.push_back(s->alpha.mean_deg[i] - sd);
      hi.push_back(s->alpha.mean_deg[i] + sd);
    }
    g.data(name, {s->alpha.y_mm, s->alpha.mean_deg, lo, hi});
    if (s->reps.size() > 1)
      add("$" + name + " using 1:3:4 with filledcurves lc rgb '" + col +
          "' fs transparent solid 0.25 title '" + name + " mean ± std'");
    add("$" + name + " using 1:2 with lines lw 2 lc rgb '" + col + "' title '" + name + " (" +
        std::to_string(s->reps.size()) + " repetition" + (s->reps.size() > 1 ? "s" : "") + ")'");
    const auto& f = s->fit;
    if (f.converged) {
      std::vector<double> y, a;
      for (int i = 0; i <= 100; ++i) {
        const double yy = f.y_min_mm + (f.y_max_mm - f.y_min_mm) * i / 100.0;
        y.push_back(yy);
        a.push_back(f.k1_deg * std::exp(-f.k2_per_mm * yy) + f.alpha_asym_deg);
      }
      g.data(name + "fit", {y, a});
      add("$" + name + "fit using 1:2 with lines dt 2 lw 2 lc rgb '" + col + "' title " +
          gnuplot_quote(name + " fit: alpha_{asym} = " + fmt(f.alpha_asym_deg, 2) + " ± " +
                        fmt(f.alpha_asym_se, 2) + "°"));
    }
  }
  g << "set xlabel 'y_h [mm]'"
    << "set ylabel 'alpha [deg]'"
    << "set grid"
    << "set key top right"
    << "set yrange [0:*]"
    << "set title 'splitting angle alpha(y_h) = k_1 e^{-k_2 y_h} + alpha_{asym}'";
  if (first)
    g << "set label 1 'no alpha(y_h) curve' at graph 0.4, graph 0.5"
      << "plot [0:1] NaN notitle";
  else
    g << plot;
  render_both(g, dir, "alpha");
}

void plot_piv(const fs::path& dir, const PivSnapshot& s, const VortexPair& v,
              const std::string& name, double speed_max, double radius) {
  GnuplotFigure g(700, 650);
  std::vector<double> x, y, sp, ax, ay, au, av;
  const std::size_t nx = s.x.size();
  const double step = nx > 1 ? s.x[1] - s.x[0] : 1.0;
  double umax = 0;
  for (std::size_t k = 0; k < s.u.size(); ++k)
    if (std::isfinite(s.u[k])) umax = std::max(umax, std::hypot(s.u[k], s.v[k]));
  const double scale = umax > 0 ? 1.5 * step / umax : 0.0;
  for (std::size_t k = 0; k < s.u.size(); ++k) {
    x.push_back(s.x[k % nx]);
    y.push_back(s.y[k / nx]);
    sp.push_back(std::hypot(s.u[k], s.v[k]));
    if ((k % nx) % 2 == 0 && (k / nx) % 2 == 0 && std::isfinite(s.u[k])) {
      ax.push_back(s.x[k % nx]);
      ay.push_back(s.y[k / nx]);
      au.push_back(s.u[k] * scale);
      av.push_back(s.v[k] * scale);
    }
  }
  g.data("speed", {x, y, sp});
  g.data("arrows", {ax, ay, au, av});
  std::string plot =
      "plot $speed using 1:2:3 with image notitle, $arrows using 1:2:3:4 with vectors head "
      "size 0.8,20 filled lc rgb 'white' notitle";
  if (v.found) {
    std::vector<double> cx{v.left.x, v.right.x}, cy{v.left.y, v.right.y};
    g.data("centres", {cx, cy});
    std::vector<double> qx, qy;
    for (const auto& c : {v.left, v.right}) {
      for (int a = 0; a <= 72; ++a) {
        qx.push_back(c.x + radius * std::cos(a * 2 * M_PI / 72));
        qy.push_back(c.y + radius * std::sin(a * 2 * M_PI / 72));
      }
      qx.push_back(NAN);
      qy.push_back(NAN);
    }
    g.data("circles", {qx, qy});
    plot +=
        ", $centres using 1:2 with points pt 7 ps 1.5 lc rgb '#ffdd00' title 'vortex centres'"
        ", $circles using 1:2 with lines lw 1 lc rgb '#ffdd00' dt 2 title '" +
        fmt(radius, 0) + " mm circles'";
  }
  g << "set xlabel 'x from the initial droplet [mm]'"
    << "set ylabel 'depth [mm]'"
    << "set yrange [*:*] reverse"
    << "set size ratio -1"
    << "set palette defined (0 '#000030', 0.3 '#2050c0', 0.6 '#30c060', 0.85 '#f0e020', 1 "
       "'#ff3000')"
    << "set cbrange [0:" + fmt(speed_max > 0 ? speed_max : 1.0, 3) + "]"
    << "set cblabel 'speed [mm/s]'"
    << "set key top right"
    << "set title " + gnuplot_quote(name + " PIV near the droplet, t = " + fmt(s.time_s, 2) + " s")
    << plot;
  render_both(g, dir, "piv_" + name);
}

// The footage frame (when it can be read) with the mask outline, or the mask alone.
cv::Mat frame_picture(const Repetition& rep, long frame) {
  cv::Mat img;
  if (!rep.footage.empty()) {
    try {
      auto src = open_frames(rep.footage, {rep.track->calibration.fps});
      while (auto f = src->next()) {
        if (f->index == frame) {
          img = f->image;
          break;
        }
        if (f->index > frame) break;
      }
    } catch (const Error&) {
      img.release();  // footage moved or gone: the mask alone
    }
  }
  const auto masks =
      tracking::read_masks(rep.track->folder / tracking::names::kMasksH5, rep.repetition);
  cv::Mat mask;
  for (std::size_t k = 0; k < masks.frame.size(); ++k)
    if (masks.frame[k] == frame) mask = masks.masks[k];
  if (img.empty()) {
    if (mask.empty()) return {};
    cv::Mat big;
    cv::resize(mask, big, {}, masks.subsample, masks.subsample, cv::INTER_NEAREST);
    cv::cvtColor(big, img, cv::COLOR_GRAY2BGR);
    return img;
  }
  if (img.depth() != CV_8U) img.convertTo(img, CV_8U, 1.0 / 256);
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  if (!mask.empty()) {
    cv::Mat big;
    cv::resize(mask, big, img.size(), 0, 0, cv::INTER_NEAREST);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(big, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, cv::Scalar(0, 200, 255), 2);
  }
  return img;
}

// Through checked writes: a full disk is an error, not an empty picture.
void write_picture(const fs::path& path, const cv::Mat& img) {
  const std::vector<std::uint8_t> png = encode_png(img, path.string());
  write_file_checked(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()),
                     path.string());
}

// A path inside the report's partial folder as it will be named once the report is complete.
std::string shown(const fs::path& p, const ReportInput& in) {
  const std::string a = p.string(), pre = in.partial.string();
  if (!pre.empty() && a.rfind(pre, 0) == 0) return in.final.string() + a.substr(pre.size());
  return a;
}

json side_provenance(const Side& s, const ReportInput& in) {
  json a = json::array();
  for (const auto& r : s.reps) {
    a.push_back({{"label", r.label},
                 {"track_folder", shown(r.track->folder, in)},
                 {"repetition", r.repetition},
                 {"footage", shown(r.footage, in)},
                 {"analysed_by_validate", r.analysed_here},
                 {"piv_file", shown(r.piv_file, in)},
                 {"tool", r.track->tool},
                 {"version", r.track->version},
                 {"command_line", r.track->command_line},
                 {"calibration", r.track->calibration.to_json()}});
  }
  return a;
}

std::string verdict_class(Verdict v) {
  return v == Verdict::Agree ? "agree" : v == Verdict::Disagree ? "disagree" : "nc";
}

}  // namespace

json write_report(const fs::path& dir, const ReportInput& in) {
  fs::create_directories(dir / "plots");
  fs::create_directories(dir / "frames");
  const Comparison* c = in.comparison;
  json doc;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<title>granudrop validate report</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:2em;max-width:1300px;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;"
    << "text-align:left;vertical-align:top}th{background:#eee}"
    << ".agree{background:#d8f5d0}.disagree{background:#f9d0d0}.nc{background:#eee}"
    << "img{max-width:100%;border:1px solid #ccc}.pair{display:flex;gap:1em}"
    << ".pair figure{flex:1;margin:0}figcaption{font-size:90%;color:#555}"
    << "code{font-size:90%}\n</style></head><body>\n"
    << "<h1>granudrop validate</h1>\n<p>" << esc(in.provenance.command_line) << "</p>\n";
  int counts[3] = {0, 0, 0};
  if (c) {
    json metrics = json::array();
    for (const auto& m : c->metrics) {
      metrics.push_back(m.to_json());
      ++counts[static_cast<int>(m.verdict)];
    }
    doc["metrics"] = metrics;
    doc["common_time_s"] = {c->t.front(), c->t.back()};
    h << "<h2>Sides</h2>\n<table><tr><th>side</th><th>what it is</th></tr>\n";
    for (const Side* s : {in.simulation, in.experiment})
      if (s)
        h << "<tr><td>" << esc(s->name) << "</td><td>" << esc(side_description(*s))
          << "</td></tr>\n";
    h << "</table>\n";
    h << "<h2>Metrics</h2>\n<p>" << counts[0] << " agree, " << counts[1] << " disagree, "
      << counts[2] << " not comparable. Each compared value is followed by its tolerance.</p>\n"
      << "<table><tr><th>metric</th><th>simulation</th><th>experiment</th>"
      << "<th>compared value (tolerance)</th><th>test</th><th>verdict</th><th>note</th></tr>\n";
    for (const auto& m : c->metrics)
      h << "<tr class=\"" << verdict_class(m.verdict) << "\"><td>" << esc(m.title) << " <code>"
        << m.id << "</code></td><td>" << esc(with_unit(m.simulation, m.unit)) << "</td><td>"
        << esc(with_unit(m.experiment, m.unit)) << "</td><td>" << esc(with_unit(m.value, m.unit))
        << (std::isfinite(m.tolerance) ? " (" + esc(with_unit(m.tolerance, m.unit)) + ")" : "")
        << "</td><td>" << esc(m.test) << "</td><td>" << to_string(m.verdict) << "</td><td>"
        << esc(m.reason) << "</td></tr>\n";
    h << "</table>\n";
    {  // Where the tolerances come from (docs/validate.md, "Tolerances from repetitions").
      json null = json::object();
      for (const auto& [id, e] : c->null.metrics) null[id] = {{"rms", e.rms}, {"pairs", e.pairs}};
      doc["null"] = {{"pairs", c->null.pairs}, {"metrics", null}};
      const std::size_t ns = in.simulation->reps.size(), ne = in.experiment->reps.size();
      const Tolerances& tol = in.tolerances;
      if (!(tol.null_factor > 0)) {
        h << "<p>Tolerances: the fixed ones below (null_factor = 0).</p>\n";
      } else {
        h << "<p>Tolerances: each metric's spread between two repetitions of one side, widened "
             "to a 95 % interval shared by the metrics (Student's t for the repetitions the "
             "spread was measured on, at 0.05 / the number of metrics) and scaled by "
             "√((1/n<sub>sim</sub> + 1/n<sub>exp</sub>)/2) for "
          << ns << " and " << ne << " repetitions"
          << (tol.null_factor == 1.0 ? std::string()
                                     : ", × " + format_number(tol.null_factor) + " (null_factor)")
          << ". ";
        if (c->null.pairs > 0)
          h << "The spread is measured here, on " << c->null.pairs
            << " pairs of repetitions within the sides. ";
        else
          h << "Neither side has two repetitions, so the spread is the shipped default, measured "
               "on "
            << format_number(tol.null_repetitions)
            << " seeds of the demo preset (validate/default_tolerances.toml, [null]); give "
               "several repetitions per side for a spread of this case's own. ";
        h << "The test column names each metric's source; a metric without one keeps its fixed "
             "tolerance.</p>\n";
      }
    }

    // Side-by-side frames at up to four matched times (Fig. 1a).
    h << "<h2>Droplet at matched times</h2>\n";
    const std::size_t n = c->masks.size();
    std::vector<std::size_t> pick;
    for (std::size_t k = 0; k < 4 && n > 0; ++k) {
      const std::size_t i = n == 1 ? 0 : k * (n - 1) / 3;
      if (pick.empty() || pick.back() != i) pick.push_back(i);
    }
    if (pick.empty()) h << "<p>No matched masks.</p>\n";
    for (std::size_t i : pick) {
      const MaskMatch& mm = c->masks[i];
      std::ostringstream stem_s;
      stem_s << 't' << std::lround(mm.t * 1000) << "ms";
      const std::string stem = stem_s.str();
      h << "<div class=\"pair\">";
      for (int side = 0; side < 2; ++side) {
        const Side& s = side ? *in.experiment : *in.simulation;
        const long frame = side ? mm.exp_frame : mm.sim_frame;
        const cv::Mat img = frame_picture(s.reps.front(), frame);
        if (img.empty()) continue;
        const std::string file = "frames/" + stem + "_" + s.name + ".png";
        write_picture(dir / file, img);
        h << "<figure><img src=\"" << file << "\" alt=\"" << s.name << " at " << fmt(mm.t, 2)
          << " s\"><figcaption>" << s.name << ", t = " << fmt(mm.t, 2) << " s (frame " << frame
          << "), IoU " << fmt(mm.iou, 3) << "</figcaption></figure>";
      }
      h << "</div>\n";
    }
    plot_trajectories(dir, *c);
    h << "<h2>Leading-edge trajectories</h2>\n<div class=\"pair\"><figure><img "
         "src=\"plots/trajectories.png\" alt=\"trajectories\"><figcaption>Also as <a "
         "href=\"plots/trajectories.svg\">SVG</a>.</figcaption></figure></div>\n";
  }
  const SideCurves* only = c ? nullptr : in.paper_curves;
  if (c || only) {
    plot_alpha(dir, c, only);
    // The caption says what plot_alpha drew: a band only where a side has several
    // repetitions, a fit only where it converged.
    std::string caption;
    for (const AlphaSide& a : alpha_sides(c, only)) {
      const SideCurves* sc = a.curves;
      caption += (caption.empty() ? "" : "; ") + a.name + ": mean of " +
                 std::to_string(sc->reps.size()) + " repetition" +
                 (sc->reps.size() == 1 ? "" : "s") +
                 (sc->reps.size() > 1 ? " with its ± std band" : " (no spread to draw)") +
                 (sc->fit.converged ? ", fit dashed" : ", no converged fit");
    }
    h << "<h2>Splitting angle</h2>\n<div class=\"pair\"><figure><img src=\"plots/alpha.png\" "
         "alt=\"alpha(y_h)\"><figcaption>"
      << esc(caption.empty() ? "No alpha(y_h) on either side." : caption + ".")
      << " Also as <a href=\"plots/alpha.svg\">SVG</a>.</figcaption></figure></div>\n";
  }
  if (c && !c->piv_sim.empty() && !c->piv_exp.empty()) {
    double vmax = 0;
    for (const auto* s : {&c->piv_sim, &c->piv_exp})
      for (std::size_t k = 0; k < s->u.size(); ++k)
        if (std::isfinite(s->u[k])) vmax = std::max(vmax, std::hypot(s->u[k], s->v[k]));
    plot_piv(dir, c->piv_sim, c->vortices_sim, "simulation", vmax, in.tolerances.circle_radius_mm);
    plot_piv(dir, c->piv_exp, c->vortices_exp, "experiment", vmax, in.tolerances.circle_radius_mm);
    h << "<h2>PIV near the droplet</h2>\n<div class=\"pair\">"
      << "<figure><img src=\"plots/piv_simulation.png\" alt=\"simulation PIV\"><figcaption><a "
         "href=\"plots/piv_simulation.svg\">SVG</a></figcaption></figure>"
      << "<figure><img src=\"plots/piv_experiment.png\" alt=\"experiment PIV\"><figcaption><a "
         "href=\"plots/piv_experiment.svg\">SVG</a></figcaption></figure></div>\n";
  }
  if (!in.paper_preset.empty()) {
    json facts = json::array();
    int fc[3] = {0, 0, 0};
    for (const auto& f : in.facts) {
      facts.push_back(f.to_json());
      ++fc[static_cast<int>(f.verdict)];
    }
    doc["paper"] = {{"preset", in.paper_preset}, {"facts", facts}};
    h << "<h2>Against the paper: " << esc(in.paper_preset) << "</h2>\n<p>" << fc[0] << " agree, "
      << fc[1] << " disagree, " << fc[2] << " not comparable.</p>\n"
      << "<table><tr><th>source</th><th>published</th><th>observed</th><th>verdict</th>"
      << "<th>note</th></tr>\n";
    for (const auto& f : in.facts)
      h << "<tr class=\"" << verdict_class(f.verdict) << "\"><td>" << esc(f.source) << "</td><td>"
        << esc(f.statement) << "</td><td>" << esc(f.observed) << "</td><td>" << to_string(f.verdict)
        << "</td><td>" << esc(f.reason) << "</td></tr>\n";
    h << "</table>\n";
  }
  doc["summary"] = {{"agree", counts[0]}, {"disagree", counts[1]}, {"not_comparable", counts[2]}};
  doc["alignment"] = {{"time_origin", to_string(in.align.time)},
                      {"motion_threshold_mm", in.align.motion_threshold_mm},
                      {"space_origin", to_string(in.align.space)},
                      {"dt_s", in.align.dt_s},
                      {"y_step_mm", in.align.y_step_mm}};
  doc["tolerances"] = in.tolerances.to_json();
  json sides = json::object();
  h << "<h2>Provenance</h2>\n<table><tr><th>repetition</th><th>footage</th><th>track "
       "output</th><th>PIV</th><th>calibration</th><th>made by</th></tr>\n";
  for (const Side* s : {in.simulation, in.experiment}) {
    if (!s) continue;
    sides[s->name] = side_provenance(*s, in);
    for (const auto& r : s->reps)
      h << "<tr><td>" << esc(r.label) << "</td><td>" << esc(shown(r.footage, in)) << "</td><td>"
        << esc(shown(r.track->folder, in)) << " (repetition " << r.repetition << ")</td><td>"
        << esc(shown(r.piv_file, in)) << "</td><td>" << esc(r.track->calibration.summary())
        << "</td><td>" << esc(r.track->tool + " " + r.track->version) << "<br><code>"
        << esc(r.track->command_line) << "</code></td></tr>\n";
  }
  h << "</table>\n<p>Alignment: time origin " << to_string(in.align.time) << ", spatial origin "
    << to_string(in.align.space) << ". Made by validate " << esc(in.provenance.version)
    << ".</p>\n<h2>Tolerances</h2>\n<table><tr><th>key</th><th>value</th></tr>\n";
  const json tolerances = in.tolerances.to_json();
  for (const std::string& key : Tolerances::keys()) {  // in the order of the shipped file
    if (!tolerances.contains(key)) continue;
    const json& value = tolerances.at(key);
    h << "<tr><td><code>" << esc(key) << "</code></td><td>"
      << esc(value.is_number() ? format_number(value.get<double>()) : value.dump())
      << "</td></tr>\n";
  }
  h << "</table>\n<p>docs/validate.md says what each key compares; <code>--tolerances "
       "FILE.toml</code> changes any of them.</p>\n</body></html>\n";
  doc["sides"] = sides;
  {
    std::ofstream f(dir / "index.html");
    f << h.str();
    if (!f) throw Error((dir / "index.html").string(), "cannot write");
  }
  write_json(dir / "metrics.json", doc, in.provenance);
  return doc;
}

}  // namespace gd::validate
