#pragma once
// The published observations of Metzger et al. as checkable facts (docs/validate.md, Paper
// facts): Fig. 1's timeline and PIV, Fig. 3, Fig. 4's friction cases, Fig. 5's size and density
// cases, and the experiments' small droplets. One analysed case (a side) is checked against the
// facts of a preset; a fact the case cannot speak to is "not comparable", with the reason.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "validate/comparison.hpp"

namespace gd::validate {

struct Fact {
  std::string id;         // "fig1_detached_7.5s"
  std::string source;     // "Fig. 1a"
  std::string statement;  // what the paper reports
  std::string observed;   // what the case shows
  Verdict verdict = Verdict::NotComparable;
  std::string reason;
  nlohmann::json to_json() const;
};

// Names accepted by --paper (aliases included), and the canonical one of a name; gd::Error
// with a "did you mean" for an unknown one.
std::vector<std::string> paper_presets();
std::string canonical_preset(const std::string& name);

// The bulk under the droplet at one time before the split (`reason` non-empty: no vortex pair
// was found then, and why).
struct ZoneSample {
  double t_s = 0, below_speed = 0, peak_speed = 0;
  std::string reason;
};
// --paper split's immobile zone (Fig. 1b, Fig. 2): there before the split when, at two times in
// a row, the mean speed under the droplet is below a quarter of the peak speed around its
// vortices (two, so that one quiet PIV snapshot makes no zone).
void judge_zone_before_split(const std::vector<ZoneSample>& samples, Fact& zone);

std::vector<Fact> check_paper_facts(const std::string& preset, const Side& side,
                                    const SideCurves& curves, const Tolerances& tol);

}  // namespace gd::validate
