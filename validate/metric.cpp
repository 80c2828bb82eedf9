#include "validate/metric.hpp"

#include <cmath>

namespace gd::validate {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Agree:
      return "agree";
    case Verdict::Disagree:
      return "disagree";
    case Verdict::NotComparable:
      return "not comparable";
  }
  return "?";
}

void Metric::decide(bool at_least) {
  if (!std::isfinite(value)) {
    if (reason.empty()) reason = "no value";
    verdict = Verdict::NotComparable;
    return;
  }
  // A small relative slack keeps a value that equals its tolerance up to rounding an agreement.
  const double slack = 1e-9 * std::max(1.0, std::abs(tolerance));
  const bool ok = at_least ? value >= tolerance - slack : value <= tolerance + slack;
  verdict = ok ? Verdict::Agree : Verdict::Disagree;
  if (test.empty()) test = at_least ? "value ≥ tolerance" : "value ≤ tolerance";
}

nlohmann::json Metric::to_json() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"id", id},
          {"title", title},
          {"unit", unit},
          {"simulation", num(simulation)},
          {"experiment", num(experiment)},
          {"value", num(value)},
          {"tolerance", num(tolerance)},
          {"test", test},
          {"verdict", to_string(verdict)},
          {"reason", reason},
          {"detail", detail}};
}

}  // namespace gd::validate
