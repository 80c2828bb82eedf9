#include "tracking/zone_table.hpp"

#include "core/csv_reader.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/json_writer.hpp"
#include "tracking/zone_names.hpp"

namespace gd::tracking {

namespace fs = std::filesystem;
namespace key = zone_names::summary;

void write_zone_csv(const fs::path& path, const std::vector<ZoneRow>& rows, const Provenance& p) {
  CsvWriter csv(
      path, p,
      std::vector<std::string>(std::begin(zone_names::kColumns), std::end(zone_names::kColumns)));
  for (const ZoneRow& r : rows)
    csv.row({static_cast<double>(r.field), static_cast<double>(r.frame), r.t_s, r.area_mm2,
             r.depth_mm, r.width_mm, static_cast<double>(r.n_vectors),
             static_cast<double>(static_cast<int>(r.flag)), r.left_px.x, r.left_px.y, r.right_px.x,
             r.right_px.y, r.mean_speed_mm_s});
  csv.commit();
}

ZoneOutput read_zone_output(const fs::path& folder) {
  if (!fs::is_directory(folder)) throw Error(folder.string(), "no such zone output folder");
  for (const char* f : {zone_names::kZoneCsv, zone_names::kSummaryJson})
    if (!fs::exists(folder / f))
      throw Error((folder / f).string(), "missing: not a complete zone output folder");
  ZoneOutput out;
  out.folder = folder;
  const fs::path sj = folder / zone_names::kSummaryJson;
  out.summary = read_json(sj);
  const auto& j = out.summary;
  if (!j.contains(key::kThreshold) || !j[key::kThreshold].is_number() ||
      !j.contains(key::kCalibration))
    throw Error(sj.string(),
                std::string("no '") + key::kThreshold + "' or calibration: not a zone summary");
  out.threshold_mm_s = j[key::kThreshold].get<double>();
  out.calibration = Calibration::from_json(j[key::kCalibration], sj.string());
  const CsvTable csv = CsvTable::read(folder / zone_names::kZoneCsv);
  for (const char* c : zone_names::kColumns)
    if (!csv.has(c)) throw Error(csv.path().string(), std::string("no column '") + c + "'");
  auto col = [&](int c) -> const std::vector<double>& {
    return csv.column(zone_names::kColumns[c]);
  };
  for (std::size_t i = 0; i < csv.rows(); ++i) {
    ZoneRow r;
    r.field = static_cast<long>(col(0)[i]);
    r.frame = static_cast<long>(col(1)[i]);
    r.t_s = col(2)[i];
    r.area_mm2 = col(3)[i];
    r.depth_mm = col(4)[i];
    r.width_mm = col(5)[i];
    r.n_vectors = static_cast<int>(col(6)[i]);
    const double flag = col(7)[i];
    if (!(flag >= 0 && flag <= 3))
      throw Error(csv.path().string(),
                  "row " + std::to_string(i + 1) + ": flag " + format_number(flag) + " unknown");
    r.flag = static_cast<ZoneFlag>(static_cast<int>(flag));
    r.left_px = {col(8)[i], col(9)[i]};
    r.right_px = {col(10)[i], col(11)[i]};
    r.mean_speed_mm_s = col(12)[i];
    out.rows.push_back(r);
  }
  if (j.contains(key::kFields) && j[key::kFields].is_number() &&
      j[key::kFields].get<std::size_t>() != out.rows.size())
    throw Error(csv.path().string(), std::to_string(out.rows.size()) + " rows for " +
                                         std::to_string(j[key::kFields].get<std::size_t>()) +
                                         " fields in summary.json (a truncated file?)");
  return out;
}

}  // namespace gd::tracking
