#pragma once
// The report folder (docs/validate.md, Report): index.html (self-contained: no network, no
// script), metrics.json, plots/*.png and *.svg (gnuplot), frames/*.png (the two sides at
// matched times, like Fig. 1a). Written into a folder the caller makes atomic.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/provenance.hpp"
#include "validate/comparison.hpp"
#include "validate/paper_facts.hpp"

namespace gd::validate {

struct ReportInput {
  const Side* simulation = nullptr;
  const Side* experiment = nullptr;          // null with --paper alone
  const Comparison* comparison = nullptr;    // null with --paper alone
  const SideCurves* paper_curves = nullptr;  // the case --paper checked
  std::string paper_preset;
  std::vector<Fact> facts;
  Tolerances tolerances;
  AlignSettings align;
  Provenance provenance;
  // Paths under `partial` are shown as under `final` (the report folder once renamed).
  std::filesystem::path partial, final;
};

// Returns the metrics.json document (without provenance, which write_json adds).
nlohmann::json write_report(const std::filesystem::path& dir, const ReportInput& in);

}  // namespace gd::validate
