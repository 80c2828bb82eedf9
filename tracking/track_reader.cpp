#include "tracking/track_reader.hpp"

#include <cstdint>

#include "core/csv_reader.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/json_writer.hpp"
#include "tracking/track_names.hpp"

namespace gd::tracking {

namespace fs = std::filesystem;
using nlohmann::json;
namespace key = names::summary;

namespace {

double num(const json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : kNaN;
}

cv::Point2d point(const json& j, const char* k) {
  if (!j.contains(k) || !j[k].is_array() || j[k].size() != 2) return {kNaN, kNaN};
  const auto& a = j[k];
  return {a[0].is_number() ? a[0].get<double>() : kNaN,
          a[1].is_number() ? a[1].get<double>() : kNaN};
}

std::vector<SplitEvent> splits_from_json(const json& a) {
  std::vector<SplitEvent> out;
  if (!a.is_array()) return out;
  for (const auto& e : a) {
    SplitEvent s;
    s.time_s = num(e, key::kTimeS);
    s.frame = e.value(key::kFrame, 0L);
    s.parent = e.value(key::kParent, 0);
    s.generation = e.value(key::kGeneration, 1);
    if (e.contains(key::kChildren)) s.children = e[key::kChildren].get<std::vector<int>>();
    s.band_below_time_s = num(e, key::kBandBelowTimeS);
    s.band_below_frame = e.contains(key::kBandBelowFrame) && e[key::kBandBelowFrame].is_number()
                             ? e[key::kBandBelowFrame].get<long>()
                             : -1;
    out.push_back(s);
  }
  return out;
}

Velocities velocities_from_json(const json& j) {
  Velocities v;
  if (!j.is_object()) return v;
  v.valid = j.value("valid", false);
  v.status = j.value("status", std::string());
  v.v_vert_mm_s = num(j, "v_vert_mm_s");
  v.v_hor_mm_s = num(j, "v_hor_mm_s");
  v.v_vert_se = num(j, "v_vert_se_mm_s");
  v.v_hor_se = num(j, "v_hor_se_mm_s");
  v.alpha_velocity_deg = num(j, "alpha_velocity_deg");
  v.points = j.value("points", 0);
  return v;
}

}  // namespace

FitResult fit_from_json(const json& j) {
  FitResult f;
  if (!j.is_object()) return f;
  f.converged = j.value("converged", false);
  f.status = j.value("status", std::string());
  f.alpha_asym_deg = num(j, key::kAlphaAsym);
  f.alpha_asym_se = num(j, key::kAlphaAsymSe);
  f.k1_deg = num(j, key::kK1);
  f.k1_se = num(j, key::kK1Se);
  f.k2_per_mm = num(j, key::kK2);
  f.k2_se = num(j, key::kK2Se);
  f.r2 = num(j, key::kR2);
  f.rmse_deg = num(j, "rmse_deg");
  const cv::Point2d r = point(j, "range_mm");
  f.y_min_mm = r.x;
  f.y_max_mm = r.y;
  f.points = j.value("points", 0);
  f.iterations = j.value("evaluations", 0);
  return f;
}

TrackOutput read_track_output(const fs::path& folder) {
  if (!fs::is_directory(folder)) {
    if (fs::exists(folder.string() + ".partial"))
      throw Error(folder.string(),
                  "only a half-written output (" + folder.string() + ".partial) is there");
    throw Error(folder.string(), "no such track output folder");
  }
  for (const char* f : {names::kEdgesCsv, names::kSummaryJson, names::kMasksH5})
    if (!fs::exists(folder / f))
      throw Error((folder / f).string(), "missing: not a complete track output folder");
  TrackOutput out;
  out.folder = folder;
  const fs::path sj = folder / names::kSummaryJson;
  out.summary = read_json(sj);
  const json& j = out.summary;
  if (!j.contains(key::kCalibration) || !j.contains(key::kRepetitions) ||
      !j[key::kRepetitions].is_array())
    throw Error(sj.string(), "no calibration or repetitions: not a track summary");
  out.calibration = Calibration::from_json(j[key::kCalibration], sj.string());
  if (!out.calibration.has_scale())
    throw Error(sj.string(), "calibration: no mm_per_px (the tracker always records one)");
  if (j.contains("provenance")) {
    const json& p = j["provenance"];
    out.tool = p.value(kAttrTool, std::string());
    out.version = p.value(kAttrVersion, std::string());
    out.command_line = p.value(kAttrCommand, std::string());
  }
  out.fit = fit_from_json(j.value(key::kFit, json::object()));
  out.no_split = j.value(key::kNoSplit, false);
  auto& v = out.velocities;
  v.v_vert_mm_s = num(j, key::kVVert);
  v.v_hor_mm_s = num(j, key::kVHor);
  v.v_vert_sd = num(j, key::kVVertSd);
  v.v_hor_sd = num(j, key::kVHorSd);
  v.alpha_velocity_deg = num(j, key::kAlphaVelocity);
  v.status = j.value(key::kVelocityStatus, std::string());
  v.valid = std::isfinite(v.v_vert_mm_s) && std::isfinite(v.v_hor_mm_s);
  for (const auto& r : j[key::kRepetitions]) {
    TrackRepetitionData run;
    run.input = r.value(key::kInput, std::string());
    run.footage = r.value(key::kFootage, std::string());
    run.origin_px = point(r, key::kOriginPx);
    run.centroid0_px = point(r, key::kInitialCentroidPx);
    run.frame_size = {r.value(key::kWidthPx, 0), r.value(key::kHeightPx, 0)};
    if (r.contains(key::kStopReason) && r[key::kStopReason].is_string())
      run.stop_reason = r[key::kStopReason].get<std::string>();
    run.no_split = r.value(key::kNoSplit, false);
    run.fit = fit_from_json(r.value(key::kFit, json::object()));
    run.velocities = velocities_from_json(r.value("velocities", json::object()));
    run.splits = splits_from_json(r.value(key::kSplits, json::array()));
    run.band_below_time_s = num(r, key::kBandBelowTimeS);
    run.detachment_time_s = num(r, key::kDetachmentTimeS);
    run.band_min_mm = num(r, key::kBandMinMm);
    for (auto& e : run.splits) e.time_s = std::isfinite(e.time_s) ? e.time_s : kNaN;
    out.repetitions.push_back(std::move(run));
  }
  v.repetitions = static_cast<int>(out.repetitions.size());
  if (out.repetitions.empty()) throw Error(sj.string(), "holds no run");

  const CsvTable csv = CsvTable::read(folder / names::kEdgesCsv);
  for (const char* c : names::kEdgeColumns)
    if (!csv.has(c)) throw Error(csv.path().string(), std::string("no column '") + c + "'");
  const auto& run = csv.column(names::kEdgeColumns[0]);
  const double s = out.calibration.mm_per_px;
  for (std::size_t i = 0; i < csv.rows(); ++i) {
    const auto ri = static_cast<std::size_t>(run[i]);
    if (!(run[i] >= 0) || ri >= out.repetitions.size())
      throw Error(csv.path().string(), "row " + std::to_string(i + 1) + ": repetition " +
                                           std::to_string(run[i]) + " is not in summary.json");
    FrameRecord rec;
    rec.frame = static_cast<long>(csv.column("frame")[i]);
    rec.t_s = csv.column("t_s")[i];
    rec.left.px = {csv.column("left_x_px")[i], csv.column("left_y_px")[i]};
    rec.right.px = {csv.column("right_x_px")[i], csv.column("right_y_px")[i]};
    // The slice index is not written; a finite edge is a found one.
    rec.left.slice = std::isfinite(rec.left.px.x) ? 0 : -1;
    rec.right.slice = std::isfinite(rec.right.px.x) ? 0 : -1;
    const double yh = csv.column("y_h_mm")[i];
    rec.y_h_px = yh / s;
    rec.alpha_deg = csv.column("alpha_deg")[i];
    rec.n_fragments = static_cast<int>(csv.column("n_fragments")[i]);
    const double area = csv.column("droplet_area_mm2")[i];
    rec.droplet_area_px = area / (s * s);
    rec.n_tracers = static_cast<int>(csv.column("n_tracers")[i]);
    rec.flag = static_cast<EdgeFlag>(static_cast<int>(csv.column("edge_flag")[i]));
    const double band_mm = csv.column(names::kBandMm)[i];
    const double fragment = csv.column(names::kBandFragment)[i];
    rec.band_px = band_mm / s;
    rec.band_fragment = std::isfinite(fragment) ? static_cast<int>(fragment) : -1;
    auto& r = out.repetitions[ri];
    r.records.push_back(rec);
    r.y_h_mm.push_back(yh);
    r.area_mm2.push_back(area);
    r.band_mm.push_back(band_mm);
    r.band_diameters.push_back(csv.column(names::kBandDiameters)[i]);
  }
  return out;
}

MaskFrames read_masks(const fs::path& path, int run) {
  if (!fs::exists(path)) throw Error(path.string(), "no such file");
  const H5Reader h5(path);
  const std::string g = names::kMaskRepetitionPrefix + std::to_string(run) + "/";
  const std::string mname = g + names::kMaskMasks, fname = g + names::kMaskFrame;
  if (!h5.has(mname) || !h5.has(fname))
    throw Error(path.string(), "no masks of run " + std::to_string(run));
  MaskFrames m;
  if (h5.has_attribute("/", names::kAttrMaskSubsample))
    m.subsample = static_cast<int>(h5.number_attribute("/", names::kAttrMaskSubsample));
  if (h5.has_attribute("/", names::kAttrMaskStride))
    m.stride = static_cast<int>(h5.number_attribute("/", names::kAttrMaskStride));
  const H5Dims d = h5.dims(mname);
  if (d.size() != 3) throw Error(path.string(), mname + ": expected frames x rows x columns");
  const auto frames = h5.read<std::int64_t>(fname);
  if (frames.size() != d[0])
    throw Error(path.string(), fname + ": " + std::to_string(frames.size()) + " frames for " +
                                   std::to_string(d[0]) + " masks (a truncated file?)");
  const auto bits = h5.read<std::uint8_t>(mname);
  const int rows = static_cast<int>(d[1]), cols = static_cast<int>(d[2]);
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    cv::Mat mk(rows, cols, CV_8U);
    for (std::size_t i = 0; i < n; ++i) mk.data[i] = bits[k * n + i] ? 255 : 0;
    m.masks.push_back(mk);
    m.frame.push_back(static_cast<long>(frames[k]));
  }
  return m;
}

}  // namespace gd::tracking
