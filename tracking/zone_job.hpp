#pragma once
// One `zone` run (docs/zone.md): a PIV sequence (piv's field.h5 or CSV) and the `track` output
// folder of the same footage in, an output folder with zone.csv, summary.json and pictures out,
// committed all or none through an OutputSet. Errors name the file or the setting, never a flag.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration.hpp"
#include "core/provenance.hpp"
#include "tracking/immobilized_zone.hpp"
#include "tracking/zone_table.hpp"

namespace gd::tracking {

struct ZoneJob {
  std::string piv;     // field.h5 / field.csv
  std::string track;   // track output folder
  std::string output;  // folder
  int repetition = 0;  // which repetition of the track output the PIV belongs to
  ZoneSettings settings;
  // Fields drawn (indices in the PIV file); empty: up to four spread over the sequence.
  std::vector<long> picture_fields;
  bool picture_all = false;
  double speed_max_mm_s = 0.0;  // colour scale; 0: the largest bulk speed of the sequence
  bool quiet = false;
};

struct ZoneJobResult {
  std::vector<ZoneRow> rows;
  nlohmann::json summary;  // as written (without the provenance)
  Calibration calibration;
};

ZoneJobResult run_zone_job(const ZoneJob& job, Provenance provenance);

}  // namespace gd::tracking
