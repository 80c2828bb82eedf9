#include "validate/null_spread.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/number_text.hpp"
#include "validate/comparison.hpp"
#include "validate/student_t.hpp"

namespace gd::validate {

namespace {

// The chance that a true null disagrees on some metric.
constexpr double kFamilyLevel = 0.05;

// The floor each metric's tolerance never goes below: the measurement's own resolution where the
// fixed tolerances name one (a null of a few identical repetitions would otherwise be 0).
double floor_of(const std::string& id, const Tolerances& tol) {
  if (id == "v_vert" || id == "v_hor") return tol.velocity_floor_mm_s;
  if (id == "alpha_asym") return tol.alpha_asym_floor_deg;
  if (id == "piv_rms") return tol.piv_rms_floor_mm_s;
  if (id == "split_count") return tol.split_count;
  if (id == "alpha_rms") return tol.alpha_rms_floor_deg;
  if (id == "trajectory_rms") return tol.trajectory_floor_mm;
  return 0.0;
}

}  // namespace

double null_value(const Metric& m) {
  if (m.verdict == Verdict::NotComparable || !std::isfinite(m.value))
    return std::numeric_limits<double>::quiet_NaN();
  return m.id == "mask_iou" ? 1.0 - m.value : m.value;
}

NullSpread null_from_repetitions(const Side& sim, const Side& exp, const AlignSettings& align,
                                 const Tolerances& tol) {
  NullSpread out;
  std::map<std::string, double> sum2;
  for (const Side* side : {&sim, &exp}) {
    const std::size_t n = side->reps.size();
    if (n >= 2) out.dof += static_cast<int>(n) - 1;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        Side a{side->name, {side->reps[i]}}, b{side->name, {side->reps[j]}};
        Comparison c;
        try {
          c = compare_sides(a, b, align, tol);
        } catch (const Error&) {
          continue;  // these two share no time: they say nothing about the spread
        }
        ++out.pairs;
        for (const auto& m : c.metrics) {
          const double v = null_value(m);
          if (!std::isfinite(v)) continue;
          sum2[m.id] += v * v;
          ++out.metrics[m.id].pairs;
        }
      }
  }
  for (auto& [id, e] : out.metrics) e.rms = std::sqrt(sum2[id] / e.pairs);
  return out;
}

void judge_against_null(std::vector<Metric>& metrics, const NullSpread& reps, const Tolerances& tol,
                        int n_sim, int n_exp) {
  if (!(tol.null_factor > 0)) return;
  // Two means of n repetitions differ by sqrt(1/n_sim + 1/n_exp) sigma, two single repetitions
  // by sqrt(2) sigma: the spread measured on single pairs, scaled to these sides.
  const double scale = std::sqrt((1.0 / n_sim + 1.0 / n_exp) / 2.0);
  // The pairs' RMS is sqrt(2) times the repetitions' standard deviation s (the mean of
  // (x_i - x_j)^2 over all pairs is 2 s^2): a new difference lies within t(dof) of it, 95 %.
  const int default_dof = static_cast<int>(tol.null_repetitions) - 1;
  // "Agree on every metric" on a true null 95 % of the time: each of the m metrics judged
  // against a null gets the two-sided level 0.05 / m (Bonferroni).
  int judged = 0;
  for (const auto& m : metrics)
    judged += std::isfinite(null_value(m)) &&
              (reps.metrics.count(m.id) != 0 || tol.null_rms.count(m.id) != 0);
  const double coverage = 1.0 - kFamilyLevel / std::max(judged, 1);
  for (auto& m : metrics) {
    if (!std::isfinite(null_value(m))) continue;
    double null = 0;
    std::string source;
    int pairs = 0, dof = 0;
    if (auto it = reps.metrics.find(m.id); it != reps.metrics.end()) {
      null = it->second.rms;
      pairs = it->second.pairs;
      dof = reps.dof;
      source = "repetitions";
    } else if (auto d = tol.null_rms.find(m.id); d != tol.null_rms.end()) {
      null = d->second;
      dof = default_dof;
      source = "default";
    } else {
      continue;  // no null for this metric: the fixed tolerance stands
    }
    const double t = student_t_quantile(coverage, dof);
    const double width = tol.null_factor * t * null * scale;
    const double floor = floor_of(m.id, tol);
    const std::string spread =
        (tol.null_factor == 1.0 ? "" : format_number(tol.null_factor) + " × ") + "t(" +
        std::to_string(dof) + " dof) " + format_fixed(t, 2) + " × " +
        (source == "repetitions"
             ? "spread of " + std::to_string(pairs) + " repetition pair" + (pairs == 1 ? "" : "s")
             : std::string("default spread")) +
        " " + format_number(null) + " × " + format_fixed(scale, 2);
    m.detail["null"] = {
        {"source", source}, {"rms", null},          {"pairs", pairs}, {"dof", dof},
        {"t", t},           {"coverage", coverage}, {"scale", scale}, {"factor", tol.null_factor},
        {"floor", floor}};
    if (m.id == "mask_iou") {
      m.tolerance = std::max(0.0, 1.0 - width);
      m.test = "value ≥ 1 − " + spread;
      m.decide(true);
    } else {
      m.tolerance = std::max(floor, width);
      m.test = floor > 0 ? "value ≤ max(" + spread + ", " + format_number(floor) + ")"
                         : "value ≤ " + spread;
      m.decide();
    }
  }
}

}  // namespace gd::validate
