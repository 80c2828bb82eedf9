#pragma once
// One `validate` run, the same for every front end: load (or analyse) both sides, compare them
// metric by metric and/or check one case against the paper's facts, write the report folder
// atomically (`name.partial`, renamed when complete: an error leaves nothing under its name).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/provenance.hpp"
#include "validate/alignment.hpp"
#include "validate/comparison.hpp"
#include "validate/paper_facts.hpp"
#include "validate/side.hpp"
#include "validate/tolerances.hpp"

namespace gd::validate {

struct ValidateJob {
  SideSpec simulation{"simulation", {}, {}, {}};
  SideSpec experiment{"experiment", {}, {}, {}};  // no inputs: --paper alone
  std::string paper_preset;  // check the simulation side (or the only side) against the paper
  Tolerances tolerances;
  AlignSettings align;
  AnalysisSettings analysis;
  std::string output;  // the report folder
  bool quiet = false;
};

struct ValidateResult {
  std::vector<Metric> metrics;
  std::vector<Fact> facts;
  nlohmann::json document;  // metrics.json
};

ValidateResult run_validate_job(const ValidateJob& job, const Provenance& provenance);

}  // namespace gd::validate
