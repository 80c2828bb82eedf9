#pragma once
// One compared quantity with its verdict (docs/validate.md, Metrics).
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

namespace gd::validate {

enum class Verdict { Agree, Disagree, NotComparable };
const char* to_string(Verdict v);  // "agree" / "disagree" / "not comparable"

struct Metric {
  std::string id;     // "trajectory_rms"
  std::string title;  // "leading-edge trajectories"
  std::string unit;   // of value, simulation and experiment
  double simulation = std::numeric_limits<double>::quiet_NaN();  // each side's own figure
  double experiment = std::numeric_limits<double>::quiet_NaN();
  double value = std::numeric_limits<double>::quiet_NaN();  // the compared figure
  double tolerance = std::numeric_limits<double>::quiet_NaN();
  std::string test;  // how value meets tolerance, in words ("value ≤ tolerance")
  Verdict verdict = Verdict::NotComparable;
  std::string reason;  // why not comparable, or a note
  nlohmann::json detail = nlohmann::json::object();

  // Sets the verdict from value ≤ tolerance (or ≥ with at_least).
  void decide(bool at_least = false);
  void not_comparable(std::string why) {
    verdict = Verdict::NotComparable;
    reason = std::move(why);
  }
  nlohmann::json to_json() const;
};

}  // namespace gd::validate
