#include "tracking/zone_job.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/atomic_path.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/footage_fingerprint.hpp"
#include "core/h5_file.hpp"
#include "core/json_writer.hpp"
#include "core/output_set.hpp"
#include "core/progress.hpp"
#include "piv/field_reader.hpp"
#include "tracking/droplet_underside.hpp"
#include "tracking/track_names.hpp"
#include "tracking/track_reader.hpp"
#include "tracking/zone_names.hpp"
#include "tracking/zone_picture.hpp"
#include "tracking/zone_speed_map.hpp"

namespace gd::tracking {

namespace fs = std::filesystem;
using nlohmann::json;
namespace key = zone_names::summary;

namespace {

bool differ(double a, double b) {
  return std::abs(a - b) > 1e-4 * std::max(std::abs(a), std::abs(b));
}

// The track output's calibration, checked against the PIV file's where that has one: both must
// describe the same footage (PIV CSV stores 6 decimals, hence the relative 1e-4).
Calibration resolve_calibration(const Calibration& track, const Calibration& piv,
                                const std::string& track_where, const std::string& piv_where) {
  Calibration cal = track;
  if (piv.has_scale() && differ(piv.mm_per_px, track.mm_per_px))
    throw Error(piv_where, "mm_per_px " + format_number(piv.mm_per_px) +
                               " differs from the track output's " +
                               format_number(track.mm_per_px) + ": not the same footage");
  if (piv.has_fps() && cal.has_fps() && differ(piv.fps, cal.fps))
    throw Error(piv_where, "fps " + format_number(piv.fps) + " differs from the track output's " +
                               format_number(cal.fps) + ": not the same footage");
  if (!cal.has_fps()) cal.fps = piv.fps;
  if (!cal.has_fps())
    throw Error(track_where, "no frame rate in it nor in the PIV file: speeds need fps");
  return cal;
}

std::vector<std::size_t> pictured(const ZoneJob& job, std::size_t n) {
  std::vector<std::size_t> out;
  if (job.picture_all) {
    for (std::size_t k = 0; k < n; ++k) out.push_back(k);
  } else if (!job.picture_fields.empty()) {
    for (long k : job.picture_fields) {
      if (k < 0 || static_cast<std::size_t>(k) >= n)
        throw Error("pictures", "field " + std::to_string(k) + " is not in the PIV file (it has " +
                                    std::to_string(n) + ": 0.." + std::to_string(n - 1) + ")");
      out.push_back(static_cast<std::size_t>(k));
    }
  } else {
    const std::size_t m = std::min<std::size_t>(4, n);
    for (std::size_t q = 0; q < m; ++q) out.push_back(m > 1 ? q * (n - 1) / (m - 1) : 0);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The tracker's droplet masks of this repetition with their times, when masks.h5 holds any
// (a track run keeps every --mask-stride-th frame's); none: the chord alone is the underside.
struct TimedMasks {
  MaskFrames frames;
  std::vector<double> t_s;
  std::vector<const FrameRecord*> record;  // the mask frame's tracked edges (null: unusable)
};
TimedMasks timed_masks(const fs::path& track, int repetition,
                       const std::vector<FrameRecord>& records, double frame_dt) {
  TimedMasks m;
  const fs::path file = track / names::kMasksH5;
  std::error_code ec;
  if (!fs::exists(file, ec)) return m;
  {
    const H5Reader h5(file);
    const std::string g = names::kMaskRepetitionPrefix + std::to_string(repetition) + "/";
    if (!h5.has(g + names::kMaskMasks) || !h5.has(g + names::kMaskFrame)) return m;
  }
  m.frames = read_masks(file, repetition);
  for (long f : m.frames.frame) {
    double t = static_cast<double>(f) * frame_dt;
    const FrameRecord* rec = nullptr;
    for (const FrameRecord& r : records)
      if (r.frame == f) {
        if (std::isfinite(r.t_s)) t = r.t_s;
        if (r.usable()) rec = &r;
      }
    m.t_s.push_back(t);
    m.record.push_back(rec);
  }
  return m;
}

// The usable mask nearest in time to t, when it is at most one mask interval away; -1: none.
long mask_near(const TimedMasks& m, double t, double frame_dt) {
  long best = -1;
  double gap = std::max(1, m.frames.stride) * frame_dt + 1e-9;
  for (std::size_t k = 0; k < m.t_s.size(); ++k)
    if (const double d = std::abs(m.t_s[k] - t); m.record[k] && d <= gap) {
      gap = d;
      best = static_cast<long>(k);
    }
  return best;
}

}  // namespace

ZoneJobResult run_zone_job(const ZoneJob& job, Provenance prov) {
  job.settings.validate();
  if (job.piv.empty()) throw Error("piv", "no PIV file given");
  if (job.track.empty()) throw Error("track", "no track output folder given");
  if (job.output.empty()) throw Error("output", "no output folder given");
  OutputSet outputs(prov.tool.empty() ? "zone" : prov.tool);
  std::error_code ec;
  if (fs::exists(job.piv, ec)) outputs.add_input(job.piv);
  if (fs::exists(job.track, ec)) outputs.add_input(job.track);
  outputs.declare(job.output, AtomicPath::Kind::Directory);

  const TrackOutput track = read_track_output(job.track);
  if (job.repetition < 0 || static_cast<std::size_t>(job.repetition) >= track.repetitions.size())
    throw Error("repetition", std::to_string(job.repetition) + " is not in " + job.track +
                                  " (it holds " + std::to_string(track.repetitions.size()) +
                                  ": 0.." + std::to_string(track.repetitions.size() - 1) + ")");
  const auto& records = track.repetitions[static_cast<std::size_t>(job.repetition)].records;
  if (!fs::exists(job.piv)) throw Error(job.piv, "no such PIV file");
  const piv::FieldSeries series = piv::read_field(job.piv);
  if (series.fields.empty()) throw Error(job.piv, "holds no vector field");
  series.calibration.require_similarity(job.piv);
  // The PIV must be of the footage this repetition tracked, not merely of its mm per px.
  check_same_footage(
      job.piv, series.footage, job.track + " (repetition " + std::to_string(job.repetition) + ")",
      track.repetitions[static_cast<std::size_t>(job.repetition)].footage, job.quiet);
  const Calibration cal =
      resolve_calibration(track.calibration, series.calibration,
                          (fs::path(job.track) / "summary.json").string(), job.piv);
  prov.calibration = cal;

  const std::size_t n = series.fields.size();
  std::vector<SpeedGrid> grids;
  grids.reserve(n);
  for (const auto& f : series.fields) grids.push_back(speed_grid(f, cal, job.piv));
  double vmax = job.speed_max_mm_s;
  if (!(vmax > 0)) {
    for (const auto& g : grids)
      for (int j = 0; j < g.speed.rows; ++j)
        for (int i = 0; i < g.speed.cols; ++i)
          if (const double v = g.speed.at<double>(j, i); std::isfinite(v)) vmax = std::max(vmax, v);
    if (!(vmax > 0)) vmax = 2 * job.settings.threshold_mm_s;
  }

  // Fields are matched to the tracked frames by time, both on the footage's frame clock.
  const double frame_dt = 1.0 / cal.fps;
  double t_first = kNaN, t_last = kNaN;
  for (const auto& r : records)
    if (r.usable() && std::isfinite(r.t_s)) {
      t_first = std::isnan(t_first) ? r.t_s : std::min(t_first, r.t_s);
      t_last = std::isnan(t_last) ? r.t_s : std::max(t_last, r.t_s);
    }
  const TimedMasks masks = timed_masks(job.track, job.repetition, records, frame_dt);
  long from_mask = 0;
  const std::vector<std::size_t> pics = pictured(job, n);
  std::vector<ZoneRow> rows;
  json pic_names = json::array();
  // Pictures go into the folder's partial as they are drawn (a long sequence with
  // `--pictures all` is never held); a failure later removes the partial with them.
  AtomicPath out(job.output, AtomicPath::Kind::Directory, false, &outputs);
  const fs::path dir = out.partial();
  Progress progress("zone", static_cast<long>(n), job.quiet, "fields");
  for (std::size_t k = 0; k < n; ++k) {
    const piv::VectorField& f = series.fields[k];
    ZoneRow row;
    row.field = static_cast<long>(k);
    row.frame = f.frame_a;
    // The time piv wrote (the middle of the field's frames); without one (a PIV file made
    // without fps), that middle through the track's fps. piv's CSV keeps no frame_b, so there
    // the fallback is frame_a + 1/2 (docs/zone.md).
    const double written = k < series.t_s.size() ? series.t_s[k] : kNaN;
    row.t_s = std::isfinite(written) ? written
                                     : 0.5 * static_cast<double>(f.frame_a + f.frame_b) * frame_dt;
    DropletUnderside u = underside_at(records, row.t_s, frame_dt);
    if (const long mk = mask_near(masks, row.t_s, frame_dt); mk >= 0 && u.valid()) {
      const FrameRecord& r = *masks.record[static_cast<std::size_t>(mk)];
      follow_mask(u, masks.frames.masks[static_cast<std::size_t>(mk)], masks.frames.subsample,
                  r.left.px, r.right.px);
      ++from_mask;
    }
    const SpeedGrid grid = smooth_in_time(grids, k, job.settings.smooth_fields);
    const ZoneResult z = find_immobilized_zone(grid, u, job.settings, cal.mm_per_px);
    row.area_mm2 = z.area_mm2;
    row.depth_mm = z.depth_mm;
    row.width_mm = z.width_mm;
    row.n_vectors = z.n_vectors;
    row.flag = z.flag;
    row.left_px = u.left;
    row.right_px = u.right;
    row.mean_speed_mm_s = z.mean_speed_mm_s;
    rows.push_back(row);
    if (std::binary_search(pics.begin(), pics.end(), k)) {
      const std::string title = "field " + std::to_string(k) + ", t = " + format_fixed(row.t_s, 2) +
                                " s: " + to_string(z.flag) + ", area " +
                                format_fixed(z.area_mm2, 0) + " mm^2 (< " +
                                format_number(job.settings.threshold_mm_s) + " mm/s)";
      const std::string name =
          zone_names::kPicturePrefix + std::to_string(k) + zone_names::kPictureExtension;
      write_zone_picture(dir / name,
                         render_zone_picture(interpolate_speed(grid), z, u, cal, vmax,
                                             job.settings.threshold_mm_s, title),
                         (fs::path(job.output) / name).string());
      pic_names.push_back(name);
    }
    progress.advance();
  }
  progress.finish();
  const bool any_droplet = std::any_of(
      rows.begin(), rows.end(), [](const ZoneRow& r) { return r.flag != ZoneFlag::NoDroplet; });
  if (!any_droplet)
    throw Error(job.piv, "no field meets the tracked droplet (fields at " +
                             format_fixed(rows.front().t_s, 3) + ".." +
                             format_fixed(rows.back().t_s, 3) + " s, usable edges at " +
                             format_fixed(t_first, 3) + ".." + format_fixed(t_last, 3) +
                             " s): not the same footage, or no usable leading edges");

  json s;
  s[key::kThreshold] = job.settings.threshold_mm_s;
  s[key::kThresholdSource] =
      job.settings.threshold_mm_s == ZoneSettings{}.threshold_mm_s
          ? "default: a quarter of the 20 mm/s highest bulk speed of Fig. 1b (docs/zone.md)"
          : "set by the user";
  s[key::kSettings] = {{"threshold_mm_s", job.settings.threshold_mm_s},
                       {"touch_spacings", job.settings.touch_spacings},
                       {"smooth_fields", job.settings.smooth_fields},
                       {"repetition", job.repetition},
                       {"speed_max_mm_s", vmax}};
  s[key::kCalibration] = cal.to_json();
  s[key::kPivInput] = job.piv;
  s[key::kTrackInput] = job.track;
  s[key::kRepetition] = job.repetition;
  s[key::kFields] = rows.size();
  s[key::kFieldsUndersideFromMask] = from_mask;
  s[key::kGridSpacing] = {grids.front().dx * cal.mm_per_px, grids.front().dy * cal.mm_per_px};
  json counts = json::object();
  long with_zone = 0;
  double max_area = 0, sum_area = 0;
  for (ZoneFlag fl : {ZoneFlag::Ok, ZoneFlag::NoDroplet, ZoneFlag::NoZone, ZoneFlag::Border})
    counts[to_string(fl)] =
        std::count_if(rows.begin(), rows.end(), [&](const ZoneRow& r) { return r.flag == fl; });
  for (const auto& r : rows)
    if (r.flag == ZoneFlag::Ok || r.flag == ZoneFlag::Border) {
      ++with_zone;
      max_area = std::max(max_area, r.area_mm2);
      sum_area += r.area_mm2;
    }
  s[key::kFlagCounts] = counts;
  s[key::kFieldsWithZone] = with_zone;
  s[key::kMaxArea] = max_area;
  s[key::kMeanArea] = with_zone ? json(sum_area / with_zone) : json();
  s["flag_legend"] = "0 ok, 1 no droplet, 2 no zone, 3 border (lower bounds)";
  s["definition"] =
      "connected bulk slower than threshold_mm_s below the droplet's underside (its lowest "
      "pixel per column in the nearest tracked mask, else the chord between the leading edges) "
      "and between the edges, touching the underside within touch_spacings PIV grid spacings "
      "(docs/zone.md)";
  write_zone_csv(dir / zone_names::kZoneCsv, rows, prov);
  s[key::kPictures] = pic_names;
  write_json(dir / zone_names::kSummaryJson, s, prov);
  out.commit();
  outputs.commit();
  ZoneJobResult result;
  result.rows = std::move(rows);
  result.summary = std::move(s);
  result.calibration = cal;
  return result;
}

}  // namespace gd::tracking
