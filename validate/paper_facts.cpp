#include "validate/paper_facts.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/suggest.hpp"
#include "validate/piv_compare.hpp"

namespace gd::validate {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v, int prec = 2) {
  return std::isfinite(v) ? format_fixed(v, prec) : "n/a";
}

const std::map<std::string, std::string>& aliases() {
  static const std::map<std::string, std::string> a = {{"fig1", "fig1"},
                                                       {"paper_bed", "fig1"},
                                                       {"demo", "fig1"},
                                                       {"ci", "fig1"},
                                                       {"fig3", "fig3"},
                                                       {"fig4_mu0.3", "fig4_mu0.3"},
                                                       {"fig4_mu03", "fig4_mu0.3"},
                                                       {"fig4_mu0", "fig4_mu0"},
                                                       {"fig5a", "fig5a"},
                                                       {"fig5b", "fig5b"},
                                                       {"fig5c", "fig5c"},
                                                       {"fig5d", "fig5d"},
                                                       {"fig5e", "fig5e"},
                                                       {"fig5f", "fig5f"},
                                                       {"small_droplet", "small_droplet"},
                                                       {"split", "split"},
                                                       {"split_search", "split"}};
  return a;
}

// What one case shows, over its repetitions.
struct CaseView {
  const SideCurves& c;
  double t_end() const { return c.t_end; }
  // Mean fragment count at aligned time t (NaN beyond the footage).
  double fragments_at(double t) const {
    std::vector<double> v;
    for (const auto& r : c.reps) {
      if (t < r.t_begin() || t > r.t_end()) continue;
      std::size_t best = 0;
      for (std::size_t i = 0; i < r.t.size(); ++i)
        if (std::abs(r.t[i] - t) < std::abs(r.t[best] - t)) best = i;
      v.push_back(r.n_fragments[best]);
    }
    if (v.empty()) return kNaN;
    double m = 0, s = 0;
    mean_std(v, m, s);
    return m;
  }
  double y_h_at(double t) const {
    std::vector<double> v;
    for (const auto& r : c.reps) v.push_back(interpolate(r.t, r.y_h, t, 5 * r.frame_dt));
    double m = 0, s = 0;
    mean_std(v, m, s);
    return m;
  }
  double final_y_h() const {
    std::vector<double> v;
    for (const auto& r : c.reps)
      for (std::size_t i = r.y_h.size(); i-- > 0;)
        if (std::isfinite(r.y_h[i])) {
          v.push_back(r.y_h[i]);
          break;
        }
    double m = kNaN, s = 0;
    mean_std(v, m, s);
    return m;
  }
  // Mean over repetitions of the first split of a generation (NaN when none has one).
  double first_split(int generation, int* reps_with = nullptr) const {
    std::vector<double> v;
    for (const auto& r : c.reps) {
      double best = kNaN;
      for (std::size_t k = 0; k < r.split_t.size(); ++k)
        if (r.split_generation[k] == generation && !(r.split_t[k] >= best)) best = r.split_t[k];
      if (std::isfinite(best)) v.push_back(best);
    }
    if (reps_with) *reps_with = static_cast<int>(v.size());
    double m = kNaN, s = 0;
    mean_std(v, m, s);
    return m;
  }
  int splits() const {
    std::size_t n = 0;
    for (const auto& r : c.reps) n += r.split_t.size();
    return static_cast<int>(n);
  }
};

Fact make(std::string id, std::string source, std::string statement) {
  Fact f;
  f.id = std::move(id);
  f.source = std::move(source);
  f.statement = std::move(statement);
  return f;
}

void set(Fact& f, bool ok, std::string observed) {
  f.observed = std::move(observed);
  f.verdict = ok ? Verdict::Agree : Verdict::Disagree;
}

void beyond(Fact& f, double t, const CaseView& v) {
  f.verdict = Verdict::NotComparable;
  f.reason = "the footage ends at " + fmt(v.t_end()) + " s, before " + fmt(t, 1) + " s";
}

Fact sinks_and_splits(const CaseView& v, const Tolerances& tol, const std::string& fig) {
  Fact f = make(fig + "_sinks_splits", fig, "the droplet sinks and splits");
  const double y = v.final_y_h();
  const int n = v.splits();
  set(f, y > tol.paper_motion_mm && n > 0,
      "travels " + fmt(y, 1) + " mm down, " + std::to_string(n) + " split(s)");
  return f;
}

Fact rises(const CaseView& v, const Tolerances& tol, const std::string& fig,
           const std::string& how) {
  Fact f = make(fig + "_rises", fig, "the droplet rises" + how);
  const double y = v.final_y_h();
  set(f, y < -tol.paper_motion_mm, "y_h at the end " + fmt(y, 1) + " mm (negative: up)");
  return f;
}

// The most parts a first-generation split made in any repetition (0: no split).
int first_split_children(const Side& side) {
  int children = 0;
  for (const auto& r : side.reps)
    for (const auto& e : r.data().splits)
      if (e.generation == 1)
        children = std::max<int>(children, static_cast<int>(e.children.size()));
  return children;
}

// Every tracked frame of every repetition before the first split at s1 (all of them when NaN).
template <class F>
void before_split(const Side& side, double s1, F&& fn) {
  for (const auto& r : side.reps)
    for (const auto& rec : r.data().records)
      if (!(std::isfinite(s1) && rec.t_s >= s1)) fn(rec);
}

// The vortex pair around the droplet at time `at` (Fig. 1b), or why there is none.
struct PivLook {
  VortexPair pair;
  std::string reason;  // empty: `pair` is found
};

// Looks at one side's PIV around its droplet at any time. The droplet-centre curves (the mean
// edges every 0.02 s over the footage) are resampled once, not for every time looked at.
class PivLooker {
 public:
  PivLooker(const Side& side, const SideCurves& curves, const Tolerances& tol)
      : side_(side), curves_(curves), tol_(tol), centre_(curves) {
    for (const auto& r : side.reps) {
      has_piv_ = has_piv_ || r.piv;
      if (r.piv) spacing_ = std::max(spacing_, field_spacing_mm(*r.piv));
    }
    if (!has_piv_) return;
    for (double t = curves.t_begin; t <= curves.t_end; t += 0.02) times_.push_back(t);
    centre_.lx.clear();
    centre_.rx.clear();
    centre_.ly.clear();
    centre_.ry.clear();
    for (double t : times_) {
      std::vector<double> a, b, e, d;
      for (const auto& r : centre_.reps) {
        a.push_back(interpolate(r.t, r.lx, t, 5 * r.frame_dt));
        b.push_back(interpolate(r.t, r.rx, t, 5 * r.frame_dt));
        e.push_back(interpolate(r.t, r.ly, t, 5 * r.frame_dt));
        d.push_back(interpolate(r.t, r.ry, t, 5 * r.frame_dt));
      }
      double m = 0, sd = 0;
      mean_std(a, m, sd);
      centre_.lx.push_back(m);
      mean_std(b, m, sd);
      centre_.rx.push_back(m);
      mean_std(e, m, sd);
      centre_.ly.push_back(m);
      mean_std(d, m, sd);
      centre_.ry.push_back(m);
    }
  }

  PivLook at(double t) const {
    if (!has_piv_) return {{}, "the case has no PIV"};
    const PivSnapshot snap = side_snapshot(side_, curves_, t, droplet_centre(centre_, times_, t),
                                           tol_.piv_region_mm, spacing_);
    if (snap.empty()) return {{}, "no PIV field near " + fmt(t) + " s"};
    const VortexPair p = find_vortices(snap, tol_.circle_radius_mm);
    if (!p.found) return {{}, "no vorticity extremes found"};
    return {p, {}};
  }

 private:
  const Side& side_;
  const SideCurves& curves_;
  const Tolerances& tol_;
  SideCurves centre_;  // the edge curves at times_, for the droplet centre
  std::vector<double> times_;
  bool has_piv_ = false;
  double spacing_ = 0;
};

// Fig. 1b: one vortex each side, turning opposite ways.
void set_vortices(const PivLook& look, Fact& vort) {
  if (!look.reason.empty()) {
    vort.reason = look.reason;
    return;
  }
  const VortexPair& p = look.pair;
  set(vort, p.w_left * p.w_right < 0,
      "vorticity " + fmt(p.w_left) + " /s left at (" + fmt(p.left.x, 0) + ", " + fmt(p.left.y, 0) +
          ") mm, " + fmt(p.w_right) + " /s right at (" + fmt(p.right.x, 0) + ", " +
          fmt(p.right.y, 0) + ") mm");
}

// The PIV around the droplet at time `at` (Fig. 1b): a vortex each side, the peak speed on a circle
// around each, and whether the bulk under the droplet is immobile (below a quarter of the peak).
void piv_facts_at(double at, const Side& side, const SideCurves& curves, const Tolerances& tol,
                  Fact& vort, Fact& speed, Fact& zone) {
  const PivLook look = PivLooker(side, curves, tol).at(at);
  set_vortices(look, vort);
  if (!look.reason.empty()) {
    for (auto* f : {&speed, &zone}) f->reason = look.reason;
    return;
  }
  const VortexPair& p = look.pair;
  const double sp = 0.5 * (p.speed_left + p.speed_right);
  set(speed, std::abs(sp - 20.0) <= tol.paper_speed_relative * 20.0,
      "peak " + fmt(p.speed_left, 1) + " / " + fmt(p.speed_right, 1) + " mm/s (left / right)");
  set(zone, p.below_speed < 0.25 * sp,
      "mean speed under the droplet " + fmt(p.below_speed, 1) + " mm/s against peak " + fmt(sp, 1) +
          " mm/s (immobile: below a quarter)");
}

}  // namespace

void judge_zone_before_split(const std::vector<ZoneSample>& samples, Fact& zone) {
  std::vector<const ZoneSample*> seen;
  for (const auto& z : samples)
    if (z.reason.empty()) seen.push_back(&z);
  if (seen.empty()) {
    zone.verdict = Verdict::NotComparable;
    zone.reason = samples.empty() ? "no time before the split to look at" : samples.back().reason;
    return;
  }
  const auto immobile = [](const ZoneSample& z) { return z.below_speed < 0.25 * z.peak_speed; };
  int n = 0;
  const ZoneSample* first = nullptr;
  const ZoneSample* least = seen.front();  // the lowest ratio, for the observed text
  for (std::size_t i = 0; i < seen.size(); ++i) {
    n += immobile(*seen[i]);
    if (seen[i]->below_speed * least->peak_speed < least->below_speed * seen[i]->peak_speed)
      least = seen[i];
    if (!first && i + 1 < seen.size() && immobile(*seen[i]) && immobile(*seen[i + 1]))
      first = seen[i];
  }
  const ZoneSample& shown = first ? *first : *least;
  set(zone, first != nullptr,
      "immobile (under a quarter of the peak) at " + std::to_string(n) + " of " +
          std::to_string(seen.size()) + " times from " + fmt(seen.front()->t_s) + " to " +
          fmt(seen.back()->t_s) + " s" + (first ? ", first for two in a row at " : "; lowest at ") +
          fmt(shown.t_s) + " s: " + fmt(shown.below_speed, 1) + " mm/s under the droplet against " +
          fmt(shown.peak_speed, 1) + " mm/s peak");
}

nlohmann::json Fact::to_json() const {
  return {{"id", id},
          {"source", source},
          {"statement", statement},
          {"observed", observed},
          {"verdict", to_string(verdict)},
          {"reason", reason}};
}

std::vector<std::string> paper_presets() {
  std::vector<std::string> n;
  for (const auto& [k, v] : aliases()) n.push_back(k);
  return n;
}

std::string canonical_preset(const std::string& name) {
  std::string key = name;
  std::replace(key.begin(), key.end(), '-', '_');
  std::transform(key.begin(), key.end(), key.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const auto it = aliases().find(key);
  if (it == aliases().end()) {
    std::string all;
    for (const auto& p : paper_presets()) all += (all.empty() ? "" : ", ") + p;
    throw Error("paper", "'" + name + "': unknown preset" + did_you_mean(key, paper_presets()) +
                             " (the presets: " + all + ")");
  }
  return it->second;
}

std::vector<Fact> check_paper_facts(const std::string& preset_name, const Side& side,
                                    const SideCurves& curves, const Tolerances& tol) {
  const std::string preset = canonical_preset(preset_name);
  const CaseView v{curves};
  const double dt = tol.paper_time_s;
  std::vector<Fact> facts;
  if (preset == "fig1") {
    {
      Fact f = make("fig1_cap_1.7s", "Fig. 1a", "cap-shaped, one droplet, sinking at 1.7 s");
      const double n = v.fragments_at(1.7), y = v.y_h_at(1.7);
      if (!std::isfinite(n))
        beyond(f, 1.7, v);
      else
        set(f, std::lround(n) == 1 && y > 0,
            fmt(n, 1) + " fragment(s), y_h " + fmt(y, 1) + " mm at 1.7 s");
      facts.push_back(f);
    }
    const double s1 = v.first_split(1);
    {
      Fact f = make("fig1_joined_3.7s", "Fig. 1a",
                    "the two daughters are still joined by a band at 3.7 s (no split yet)");
      if (v.t_end() < 3.7)
        beyond(f, 3.7, v);
      else
        set(f, !(s1 < 3.7 - dt),
            std::isfinite(s1) ? "first split at " + fmt(s1) + " s" : "no split");
      facts.push_back(f);
    }
    {
      Fact f = make("fig1_detached_7.5s", "Fig. 1a", "the daughters are fully detached by 7.5 s");
      if (v.t_end() < 7.5 && !std::isfinite(s1))
        beyond(f, 7.5, v);
      else
        set(f, s1 <= 7.5 + dt, std::isfinite(s1) ? "first split at " + fmt(s1) + " s" : "no split");
      facts.push_back(f);
    }
    {
      Fact f = make("fig1_second_split_11.2s", "Fig. 1a",
                    "each daughter thins and starts a second split by 11.2 s "
                    "(checked: a second-generation split)");
      const double s2 = v.first_split(2);
      if (v.t_end() < 11.2 && !std::isfinite(s2))
        beyond(f, 11.2, v);
      else
        set(f, s2 <= 11.2 + dt,
            std::isfinite(s2) ? "second-generation split at " + fmt(s2) + " s" : "none");
      facts.push_back(f);
    }
    // PIV at 1.7 s (Fig. 1b).
    Fact vort = make("fig1b_vortices", "Fig. 1b", "one vortex each side of the droplet at 1.7 s");
    Fact speed = make("fig1b_speed_20mm_s", "Fig. 1b",
                      "bulk speeds up to ~20 mm/s on a circle of radius 20 mm around each vortex");
    Fact zone = make("fig1b_immobile_zone", "Fig. 1b", "an immobile zone under the droplet");
    piv_facts_at(1.7, side, curves, tol, vort, speed, zone);
    facts.push_back(vort);
    facts.push_back(speed);
    facts.push_back(zone);
  } else if (preset == "fig3") {
    Fact f = make("fig3_second_split", "Fig. 3",
                  "with a thin band (U/Umf 0.92) each daughter splits again");
    const double s2 = v.first_split(2);
    set(f, std::isfinite(s2),
        std::isfinite(s2) ? "second-generation split at " + fmt(s2) + " s" : "no second split");
    facts.push_back(f);
  } else if (preset == "fig4_mu0.3") {
    Fact f = make("fig4_binary_split", "Fig. 4 (mu = 0.3)", "cap, thinning band, binary split");
    const int children = first_split_children(side);
    set(f, children == 2,
        children ? "first split into " + std::to_string(children) + " parts" : "no split");
    facts.push_back(f);
  } else if (preset == "fig4_mu0") {
    Fact f = make("fig4_no_split", "Fig. 4 (mu = 0)", "U-shaped, sinks unimpeded, no split");
    const double y = v.final_y_h();
    set(f, v.splits() == 0 && y > tol.paper_motion_mm,
        std::to_string(v.splits()) + " split(s), travels " + fmt(y, 1) + " mm");
    facts.push_back(f);
    Fact g = make("fig4_bottom_1.1s", "Fig. 4 (mu = 0)", "reaches the bottom after 1.1 s");
    std::string stop;
    for (const auto& r : side.reps)
      if (!r.data().stop_reason.empty()) stop = r.data().stop_reason;
    if (stop.empty()) {
      g.reason = "the tracking never reached a border (the footage may not show the bottom)";
    } else {
      set(g, std::abs(v.t_end() - 1.1) <= dt, "tracking ends at " + fmt(v.t_end()) + " s: " + stop);
    }
    facts.push_back(g);
  } else if (preset == "fig5a" || preset == "fig5c") {
    facts.push_back(sinks_and_splits(v, tol, preset));
  } else if (preset == "fig5e") {
    facts.push_back(sinks_and_splits(v, tol, preset));
    Fact f = make("fig5e_faster", preset, "sinks faster than (a) and (c)");
    f.reason = "needs the cases (a) and (c) beside it";
    facts.push_back(f);
  } else if (preset == "fig5b") {
    facts.push_back(rises(v, tol, preset, ""));
  } else if (preset == "fig5f") {
    facts.push_back(rises(v, tol, preset, " as a plume"));
  } else if (preset == "fig5d") {
    Fact f = make("fig5d_diffuses", preset, "no coherent motion over 15 s, only diffusion");
    const double y = v.final_y_h();
    set(f, std::abs(y) < tol.paper_motion_mm && v.splits() == 0,
        "y_h at the end " + fmt(y, 1) + " mm, " + std::to_string(v.splits()) + " split(s)");
    facts.push_back(f);
  } else if (preset == "split") {
    // The paper's sequence on any bed, without Fig. 1's clock (its times are the 400 mm bed's and
    // a 50 mm droplet's): it sinks, spreads into a cap whose two leading edges part, its lobes stay
    // joined by a band that thins, an immobile zone lies under it before the split, and it splits
    // in two (Metzger et al., III.1–3; FIG. 1 (a), FIG. 2, FIG. 3).
    const double s1 = v.first_split(1);
    {
      Fact f = make("split_sinks", "Fig. 1a", "the droplet sinks");
      const double y = v.final_y_h();
      set(f, y > tol.paper_motion_mm, "travels " + fmt(y, 1) + " mm down");
      facts.push_back(f);
    }
    {
      // Edge separation in the first usable frame against the last before the first split.
      Fact f = make("split_cap_edges", "Fig. 1a (1.7 s)",
                    "it spreads into a cap: its two leading edges part (the width grows by half)");
      double w0 = kNaN, w1 = kNaN;
      before_split(side, s1, [&](const tracking::FrameRecord& rec) {
        if (!rec.usable()) return;
        const double w = std::abs(rec.right.px.x - rec.left.px.x);
        if (!std::isfinite(w0)) w0 = w;
        w1 = w;
      });
      if (!std::isfinite(w0) || !(w0 > 0))
        f.reason = "no frame with both leading edges";
      else
        set(f, w1 >= 1.5 * w0,
            "edge separation " + fmt(w1 / w0, 2) + "x its first (before the first split)");
      facts.push_back(f);
    }
    {
      Fact f = make("split_band_thins", "Fig. 1a (3.7 s), Fig. 3",
                    "the lobes stay joined by a band that thins before they detach");
      double first = kNaN, thinnest = kNaN;
      before_split(side, s1, [&](const tracking::FrameRecord& rec) {
        if (!(rec.band_px > 0)) return;
        if (!std::isfinite(first)) first = rec.band_px;
        thinnest = std::isfinite(thinnest) ? std::min(thinnest, rec.band_px) : rec.band_px;
      });
      if (!std::isfinite(first))
        f.reason = "no band between two lobes was measured";
      else
        set(f, thinnest <= 0.5 * first,
            "band " + fmt(first, 0) + " px when first seen, thinnest " + fmt(thinnest, 0) +
                " px before the split");
      facts.push_back(f);
    }
    {
      // The vortices halfway to the split (or mid-footage without one). The zone at every
      // 0.1 s before the split: the paper's statement is "before it splits", and on a bed other
      // than the paper's the zone's time is not Fig. 1's (bench/RESULTS.md, bed200_D30: it forms
      // shortly before the split, and halfway there is none yet).
      const double t_end = std::isfinite(s1) ? s1 : curves.t_end;
      const double t = 0.5 * (curves.t_begin + t_end);
      const PivLooker piv(side, curves, tol);
      Fact vort = make("split_vortices", "Fig. 1b", "one vortex each side of the droplet");
      set_vortices(piv.at(t), vort);
      if (!vort.observed.empty()) vort.observed += " (at " + fmt(t) + " s)";
      facts.push_back(vort);
      Fact zone = make("split_immobile_zone", "Fig. 1b, Fig. 2",
                       "an immobile zone under the droplet before it splits");
      std::vector<ZoneSample> samples;
      for (double at = curves.t_begin + 0.1; at < t_end + 1e-9; at += 0.1) {
        const PivLook look = piv.at(at);
        samples.push_back({at, look.pair.below_speed,
                           0.5 * (look.pair.speed_left + look.pair.speed_right), look.reason});
      }
      judge_zone_before_split(samples, zone);
      facts.push_back(zone);
    }
    {
      Fact f = make("split_binary", "Fig. 1a (7.5 s)", "it splits into two daughters");
      const int children = first_split_children(side);
      set(f, children == 2,
          children ? "first split into " + std::to_string(children) + " parts at " + fmt(s1) + " s"
                   : "no split");
      facts.push_back(f);
    }
  } else if (preset == "small_droplet") {
    Fact f = make("small_droplet_no_split", "Figs. 6-7 (experiments)",
                  "a droplet of D <= 10 mm sinks without splitting");
    const double y = v.final_y_h();
    set(f, y > tol.paper_motion_mm && v.splits() == 0,
        "travels " + fmt(y, 1) + " mm, " + std::to_string(v.splits()) + " split(s)");
    facts.push_back(f);
  }
  return facts;
}

}  // namespace gd::validate
