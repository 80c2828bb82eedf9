// `zone`: the immobilized zone under a granular droplet (Metzger et al., Figs. 1b, 2, 3) from a
// PIV sequence and the track output of the same footage (docs/zone.md).
#include <iostream>

#include "core/cli.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "tracking/zone_job.hpp"

using namespace gd::tracking;

int main(int argc, char** argv) {
  CLI::App app{
      "zone: the immobilized zone under a granular droplet: per PIV field the connected bulk "
      "slower than a threshold below the droplet's underside (the chord between its leading "
      "edges) and between the edges; its area, depth and width in mm (zone.csv, summary.json) "
      "and pictures of the speed map with the zone outlined.\nExit status: 0 done, 1 error "
      "(nothing written), 2 usage."};
  gd::CommonOptions common;
  gd::add_common_options(app, common,
                         "zone --piv field.h5 --track track_out/ -o zone_out/\n"
                         "  zone --piv field.h5 --track track_out/ -o zone_out/ --threshold 3 "
                         "--pictures all");
  ZoneJob job;
  std::string pictures;
  app.add_option("--piv", job.piv, "PIV fields of the footage (piv's .h5 or .csv)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--track", job.track, "track output folder of the same footage")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("-o,--output", job.output,
                 "output folder (zone.csv, summary.json, zone_field<K>.png)")
      ->required();
  app.add_option("--threshold", job.settings.threshold_mm_s,
                 "bulk slower than this is immobile [mm/s] (default: a quarter of Fig. 1b's "
                 "20 mm/s peak)")
      ->check(gd::positive_number())
      ->capture_default_str();
  app.add_option("--touch", job.settings.touch_spacings,
                 "the zone must reach within this many PIV grid spacings of the underside")
      ->check(gd::non_negative_number())
      ->capture_default_str();
  app.add_option("--smooth", job.settings.smooth_fields,
                 "average the speed over this many fields (odd; centred) before thresholding")
      ->check(gd::positive_number())
      ->capture_default_str();
  app.add_option("--repetition", job.repetition,
                 "repetition of the track output the PIV belongs to")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--pictures", pictures,
                 "fields to draw: 'all' or a comma list of field indices (default: up to four "
                 "spread over the sequence)");
  app.add_option("--speed-max", job.speed_max_mm_s,
                 "top of the pictures' colour scale [mm/s] (default: the sequence's largest speed)")
      ->check(gd::positive_number());

  return gd::run_cli("zone", app, argc, argv, [&] {
    gd::Provenance prov = gd::Provenance::for_tool("zone", argc, argv);
    if (job.settings.smooth_fields % 2 == 0)
      throw gd::UsageError("--smooth must be odd (a centred average), got " +
                           std::to_string(job.settings.smooth_fields));
    if (pictures == "all") {
      job.picture_all = true;
    } else if (!pictures.empty()) {
      std::size_t at = 0;
      while (at <= pictures.size()) {
        const std::size_t comma = std::min(pictures.find(',', at), pictures.size());
        const std::string item = pictures.substr(at, comma - at);
        std::size_t used = 0;
        long k = -1;
        try {
          k = std::stol(item, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (item.empty() || used != item.size() || k < 0)
          throw gd::UsageError("--pictures: '" + item +
                               "' is not a field index (use 'all' or e.g. 0,5,10)");
        job.picture_fields.push_back(k);
        at = comma + 1;
      }
    }
    job.quiet = common.quiet;
    ZoneJobResult r;
    try {
      r = run_zone_job(job, prov);
    } catch (const gd::Error& e) {
      if (e.where() == "pictures") throw gd::UsageError("--pictures: " + e.reason());
      if (e.where() == "repetition") throw gd::UsageError("--repetition: " + e.reason());
      throw;
    }
    long with_zone = 0;
    double max_area = 0;
    for (const auto& row : r.rows)
      if (row.flag == ZoneFlag::Ok || row.flag == ZoneFlag::Border) {
        ++with_zone;
        max_area = std::max(max_area, row.area_mm2);
      }
    std::cout << "immobilized zone (< " << gd::format_number(job.settings.threshold_mm_s)
              << " mm/s) in " << with_zone << " of " << r.rows.size() << " fields, largest area "
              << gd::format_fixed(max_area, 1) << " mm^2; results in " << job.output << "\n";
  });
}
