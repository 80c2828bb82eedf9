#include "tracking/track_outputs.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/csv_writer.hpp"
#include "core/gnuplot.hpp"
#include "tracking/track_names.hpp"

namespace gd::tracking {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json point_json(cv::Point2d p) {
  return {num(p.x), num(p.y)};
}

json fit_json(const FitResult& f) {
  const bool ok = f.converged;
  return {{"converged", ok},
          {"status", f.status},
          {"alpha_asym_deg", ok ? num(f.alpha_asym_deg) : json()},
          {"alpha_asym_se_deg", ok ? num(f.alpha_asym_se) : json()},
          {"k1_deg", ok ? num(f.k1_deg) : json()},
          {"k1_se_deg", ok ? num(f.k1_se) : json()},
          {"k2_per_mm", ok ? num(f.k2_per_mm) : json()},
          {"k2_se_per_mm", ok ? num(f.k2_se) : json()},
          {"r2", ok ? num(f.r2) : json()},
          {"rmse_deg", ok ? num(f.rmse_deg) : json()},
          {"range_mm", {num(f.y_min_mm), num(f.y_max_mm)}},
          {"points", f.points},
          {"evaluations", f.iterations}};
}

json velocities_json(const Velocities& v, const Calibration& cal) {
  return {{"valid", v.valid},
          {"status", v.status},
          {"v_vert_mm_s", num(v.v_vert_mm_s)},
          {"v_hor_mm_s", num(v.v_hor_mm_s)},
          {"v_vert_se_mm_s", num(v.v_vert_se)},
          {"v_hor_se_mm_s", num(v.v_hor_se)},
          {"alpha_velocity_deg", num(v.alpha_velocity_deg)},
          {"left_v_mm_s", {num(v.left_vx), num(v.left_vy)}},
          {"right_v_mm_s", {num(v.right_vx), num(v.right_vy)}},
          {"window_frames", {v.first_frame, v.last_frame}},
          {"window_s", {num(cal.time_s(v.first_frame)), num(cal.time_s(v.last_frame))}},
          {"points", v.points}};
}

json splits_json(const std::vector<SplitEvent>& splits, int run, bool with_run) {
  json a = json::array();
  for (const auto& e : splits) {
    json j = {{"time_s", num(e.time_s)},
              {"frame", e.frame},
              {"parent", e.parent},
              {"children", e.children},
              {"generation", e.generation},
              {names::summary::kBandBelowTimeS, num(e.band_below_time_s)},
              {names::summary::kBandBelowFrame,
               e.band_below_frame < 0 ? json() : json(e.band_below_frame)}};
    if (with_run) j["repetition"] = run;
    a.push_back(j);
  }
  return a;
}

json fragments_json(const std::vector<FragmentInfo>& fr) {
  json a = json::array();
  for (const auto& f : fr)
    a.push_back({{"id", f.id},
                 {"parent", f.parent < 0 ? json() : json(f.parent)},
                 {"generation", f.generation},
                 {"first_frame", f.first_frame},
                 {"last_frame", f.last_frame},
                 {"merged_into", f.merged_into < 0 ? json() : json(f.merged_into)}});
  return a;
}

// The first split of the initial droplet (frame -1: none).
SplitEvent detachment(const RepetitionResult& r) {
  for (const auto& e : r.splits)
    if (e.generation == 1) return e;
  SplitEvent none;
  none.frame = -1;
  return none;
}

// The thinnest band measured before the first split (NaN: never two lobes).
double band_min_px(const RepetitionResult& r) {
  const long end = detachment(r).frame;
  double m = kNaN;
  for (const auto& rec : r.records)
    if ((end < 0 || rec.frame < end) && std::isfinite(rec.band_px) && !(rec.band_px >= m))
      m = rec.band_px;
  return m;
}

std::string fmt(double v, int prec = 3) {
  return format_fixed(v, prec);
}

}  // namespace

void write_edges_csv(const fs::path& path, const TrackReport& rep, const Provenance& prov) {
  const Calibration& cal = prov.calibration;
  CsvWriter csv(
      path, prov,
      std::vector<std::string>(std::begin(names::kEdgeColumns), std::end(names::kEdgeColumns)));
  for (std::size_t i = 0; i < rep.repetitions.size(); ++i)
    for (const auto& r : rep.repetitions[i].records) {
      const cv::Point2d lm = cal.to_mm(r.left.px), rm = cal.to_mm(r.right.px);
      csv.row({static_cast<double>(i),
               static_cast<double>(r.frame),
               r.t_s,
               r.left.px.x,
               r.left.px.y,
               r.right.px.x,
               r.right.px.y,
               lm.x,
               lm.y,
               rm.x,
               rm.y,
               r.y_h_px * cal.mm_per_px,
               r.alpha_deg,
               static_cast<double>(r.n_fragments),
               r.droplet_area_px * cal.mm_per_px * cal.mm_per_px,
               static_cast<double>(r.n_tracers),
               static_cast<double>(static_cast<int>(r.flag)),
               r.band_px * cal.mm_per_px,
               r.band_px / rep.repetitions[i].droplet_px,
               r.band_fragment < 0 ? kNaN : static_cast<double>(r.band_fragment)});
    }
  csv.commit();
}

void write_alpha_mean_csv(const fs::path& path, const TrackReport& rep, const Provenance& prov) {
  CsvWriter csv(path, prov,
                std::vector<std::string>(std::begin(names::kAlphaMeanColumns),
                                         std::end(names::kAlphaMeanColumns)));
  for (std::size_t i = 0; i < rep.mean.y_mm.size(); ++i)
    csv.row({rep.mean.y_mm[i], rep.mean.mean_deg[i], rep.mean.std_deg[i],
             static_cast<double>(rep.mean.repetitions[i])});
  csv.commit();
}

json summary_json(const TrackReport& rep, const TrackerSettings& s, const Calibration& cal) {
  json j;
  const FitResult& f = rep.fit;
  const bool ok = f.converged;
  // The headline numbers (the keys), null when there is no converged fit.
  j[names::summary::kAlphaAsym] = ok ? num(f.alpha_asym_deg) : json();
  j[names::summary::kAlphaAsymSe] = ok ? num(f.alpha_asym_se) : json();
  j[names::summary::kK1] = ok ? num(f.k1_deg) : json();
  j[names::summary::kK1Se] = ok ? num(f.k1_se) : json();
  j[names::summary::kK2] = ok ? num(f.k2_per_mm) : json();
  j[names::summary::kK2Se] = ok ? num(f.k2_se) : json();
  j[names::summary::kR2] = ok ? num(f.r2) : json();
  j[names::summary::kFitRange] = {num(f.y_min_mm), num(f.y_max_mm)};
  j[names::summary::kFitConverged] = ok;
  j[names::summary::kFitStatus] = f.status;
  j["fit_of"] = rep.repetitions.size() > 1 ? "mean of the repetitions on a common y_h grid"
                                           : "the repetition's frames";
  j[names::summary::kFit] = fit_json(f);
  const VelocitySummary& v = rep.velocities;
  j[names::summary::kVVert] = num(v.v_vert_mm_s);
  j[names::summary::kVHor] = num(v.v_hor_mm_s);
  j[names::summary::kVVertSd] = num(v.v_vert_sd);
  j[names::summary::kVHorSd] = num(v.v_hor_sd);
  j[names::summary::kAlphaVelocity] = num(v.alpha_velocity_deg);
  j["alpha_velocity_sd_deg"] = num(v.alpha_velocity_sd);
  j[names::summary::kVelocityStatus] = v.status;
  j[names::summary::kNoSplit] = rep.no_split;
  const bool many = rep.repetitions.size() > 1;
  json splits = json::array();
  for (std::size_t i = 0; i < rep.repetitions.size(); ++i)
    for (auto& e : splits_json(rep.repetitions[i].splits, static_cast<int>(i), many))
      splits.push_back(e);
  j[names::summary::kSplits] = splits;
  j[names::summary::kNRepetitions] = rep.repetitions.size();
  // The band's timeline (Fig. 1, Fig. 3), one value per repetition.
  json below = json::array(), detach = json::array();
  for (const auto& r : rep.repetitions) {
    below.push_back(num(r.band_below_time_s));
    detach.push_back(num(detachment(r).time_s));
  }
  j[names::summary::kBandCriterion] = s.band.criterion_diameters;
  j[names::summary::kBandBelowTimeS] = below;
  j[names::summary::kDetachmentTimeS] = detach;
  json repetitions = json::array();
  for (std::size_t i = 0; i < rep.repetitions.size(); ++i) {
    const RepetitionResult& r = rep.repetitions[i];
    int max_frag = 0;
    for (const auto& rec : r.records) max_frag = std::max(max_frag, rec.n_fragments);
    repetitions.push_back(
        {{names::summary::kInput, r.input},
         {names::summary::kFootage, r.footage},
         {"frames", r.frames_read},
         {"first_frame", r.records.empty() ? json() : json(r.records.front().frame)},
         {"last_frame", r.records.empty() ? json() : json(r.records.back().frame)},
         {names::summary::kWidthPx, r.frame_size.width},
         {names::summary::kHeightPx, r.frame_size.height},
         {names::summary::kStopReason, r.stop_reason.empty() ? json() : json(r.stop_reason)},
         {names::summary::kOriginPx, point_json(r.origin_px)},
         {"origin_mode", to_string(s.origin)},
         {"initial_left_edge_px", point_json(r.left0.px)},
         {"initial_right_edge_px", point_json(r.right0.px)},
         {names::summary::kInitialCentroidPx, point_json(r.centroid0_px)},
         {"initial_area_mm2", r.initial_area_px * cal.mm_per_px * cal.mm_per_px},
         {"white_threshold",
          {{"method", s.segmentation.white.otsu ? "otsu" : "fixed"}, {"value", r.white_threshold}}},
         {"fraction_threshold",
          {{"method", s.segmentation.fraction.otsu ? "otsu" : "fixed"},
           {"value", r.fraction_threshold}}},
         {"dark_level", r.dark_level},
         {"max_fragments", max_frag},
         {names::summary::kBandBelowTimeS, num(r.band_below_time_s)},
         {names::summary::kBandBelowFrame,
          r.band_below_frame < 0 ? json() : json(r.band_below_frame)},
         {names::summary::kDetachmentTimeS, num(detachment(r).time_s)},
         {names::summary::kDetachmentFrame,
          detachment(r).frame < 0 ? json() : json(detachment(r).frame)},
         {names::summary::kBandMinMm, num(band_min_px(r) * cal.mm_per_px)},
         {"no_split", r.no_split},
         {"fit_last_frame", r.fit_last_frame},
         {"fit", fit_json(r.fit)},
         {"velocities", velocities_json(r.velocities, cal)},
         {"splits", splits_json(r.splits, static_cast<int>(i), false)},
         {"fragments", fragments_json(r.fragments)}});
  }
  j[names::summary::kRepetitions] = repetitions;
  j[names::summary::kCalibration] = cal.to_json();
  j[names::summary::kSettings] = s.to_json();
  const PixelSettings p = pixels(s, cal.mm_per_px);
  j["settings_px"] = {{"bulk_particle_px", p.bulk_px},
                      {"droplet_particle_px", p.droplet_px},
                      {"window_px", p.window_px},
                      {"morphology_px", p.morphology_px},
                      {"min_area_px", p.min_area_px}};
  return j;
}

void plot_alpha(const fs::path& png, const TrackReport& rep) {
  GnuplotFigure g(900, 600);
  std::string plot = "plot ";
  bool first = true;
  auto add = [&](const std::string& item) {
    plot += (first ? "" : ", ") + item;
    first = false;
  };
  const bool many = rep.repetitions.size() > 1;
  for (std::size_t i = 0; i < rep.repetitions.size(); ++i) {
    const auto& a = rep.repetitions[i].alpha;
    const std::string name = "repetition" + std::to_string(i);
    g.data(name, {a.y_mm, a.alpha_deg});
    add("$" + name + " using 1:2 with points pt 7 ps 0.4 lc rgb '" +
        (many ? "#9a9a9a" : "#1f4e9a") + "' title " +
        gnuplot_quote(many ? "repetition " + std::to_string(i + 1) : "alpha per frame"));
  }
  if (many && !rep.mean.y_mm.empty()) {
    std::vector<double> lo, hi;
    for (std::size_t i = 0; i < rep.mean.y_mm.size(); ++i) {
      lo.push_back(rep.mean.mean_deg[i] - rep.mean.std_deg[i]);
      hi.push_back(rep.mean.mean_deg[i] + rep.mean.std_deg[i]);
    }
    g.data("mean", {rep.mean.y_mm, rep.mean.mean_deg, lo, hi});
    plot =
        "plot $mean using 1:3:4 with filledcurves lc rgb '#a8c4ee' fs transparent solid 0.5 "
        "title 'mean ± std', $mean using 1:2 with lines lw 2 lc rgb '#1f4e9a' title 'mean', " +
        plot.substr(5);
  }
  const FitResult& f = rep.fit;
  if (f.converged) {
    std::vector<double> y, a;
    for (int i = 0; i <= 200; ++i) {
      const double yy = f.y_min_mm + (f.y_max_mm - f.y_min_mm) * i / 200.0;
      y.push_back(yy);
      a.push_back(f.k1_deg * std::exp(-f.k2_per_mm * yy) + f.alpha_asym_deg);
    }
    g.data("fit", {y, a});
    add("$fit using 1:2 with lines dt 2 lw 2 lc rgb '#d62728' title " +
        gnuplot_quote("fit: alpha_{asym} = " + fmt(f.alpha_asym_deg, 2) + " ± " +
                      fmt(f.alpha_asym_se, 2) + "°, k_2 = " + fmt(f.k2_per_mm, 4) + " ± " +
                      fmt(f.k2_se, 4) + " /mm, R^2 = " + fmt(f.r2, 4)));
  }
  g << "set xlabel 'y_h [mm]'"
    << "set ylabel 'alpha [deg]'"
    << "set grid"
    << "set key top right"
    << "set title " +
           gnuplot_quote(f.converged
                             ? "splitting angle, alpha(y_h) = k_1 e^{-k_2 y_h} + alpha_{asym}"
                             : "splitting angle (no fit: " + f.status + ")")
    << "set yrange [0:*]";
  if (first) {  // nothing to plot
    g << "set label 1 'no data' at graph 0.45, graph 0.5"
      << "plot [0:1] NaN notitle";
  } else {
    g << plot;
  }
  g.render_png(png);
}

void plot_trajectories(const fs::path& png, const TrackReport& rep, const Calibration& cal) {
  const RepetitionResult& r = rep.repetitions.front();
  const double s = cal.mm_per_px;
  GnuplotFigure g(900, 700);
  // The last frame as a grey image, subsampled to at most 320 px across, in mm from the origin.
  if (!r.last_frame.empty()) {
    const int step = std::max(1, (r.last_frame.cols + 319) / 320);
    std::vector<double> x, y, v;
    for (int yy = 0; yy < r.last_frame.rows; yy += step)
      for (int xx = 0; xx < r.last_frame.cols; xx += step) {
        x.push_back((xx - r.origin_px.x) * s);
        y.push_back((yy - r.origin_px.y) * s);
        v.push_back(r.last_frame.at<uchar>(yy, xx));
      }
    g.data("img", {x, y, v});
  }
  std::vector<double> lx, ly, rx, ry;
  for (const auto& rec : r.records) {
    const bool ok = rec.usable();
    lx.push_back(ok ? (rec.left.px.x - r.origin_px.x) * s : kNaN);
    ly.push_back(ok ? (rec.left.px.y - r.origin_px.y) * s : kNaN);
    rx.push_back(ok ? (rec.right.px.x - r.origin_px.x) * s : kNaN);
    ry.push_back(ok ? (rec.right.px.y - r.origin_px.y) * s : kNaN);
  }
  g.data("left", {lx, ly});
  g.data("right", {rx, ry});
  std::vector<double> ox{0.0}, oy{0.0};
  g.data("origin", {ox, oy});
  g << "set xlabel 'x from the origin [mm]'"
    << "set ylabel 'depth below the origin [mm]'"
    << "set yrange [*:*] reverse"
    << "set size ratio -1"
    << "set palette grey"
    << "unset colorbox"
    << "set key top right box opaque"
    << "set title " +
           gnuplot_quote("leading-edge trajectories over the last frame (" +
                         std::to_string(r.records.empty() ? 0 : r.records.back().frame) + ")");
  std::string plot = "plot ";
  if (!r.last_frame.empty()) plot += "$img using 1:2:3 with image notitle, ";
  plot +=
      "$left using 1:2 with lines lw 2 lc rgb '#ff7f0e' title 'left edge', "
      "$right using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'right edge', "
      "$origin using 1:2 with points pt 6 ps 2 lc rgb '#d62728' title 'origin'";
  g << plot;
  g.render_png(png);
}

MaskWriter::MaskWriter(const fs::path& path, const Provenance& prov, int subsample, int stride)
    : h5_(path, prov), subsample_(std::max(1, subsample)), stride_(std::max(1, stride)) {
  h5_.attribute("/", names::kAttrMaskSubsample, static_cast<double>(subsample_));
  h5_.attribute("/", names::kAttrMaskStride, static_cast<double>(stride_));
}

MaskWriter::~MaskWriter() = default;

void MaskWriter::begin_repetition(int run, cv::Size size) {
  size_ = {(size.width + subsample_ - 1) / subsample_, (size.height + subsample_ - 1) / subsample_};
  const std::string g = names::kMaskRepetitionPrefix + std::to_string(run);
  masks_ = std::make_unique<H5Appender>(h5_.appender<std::uint8_t>(
      g + "/" + names::kMaskMasks,
      {static_cast<unsigned long long>(size_.height), static_cast<unsigned long long>(size_.width)},
      "1"));
  frames_ = std::make_unique<H5Appender>(
      h5_.appender<std::int64_t>(g + "/" + names::kMaskFrame, {}, "frame"));
}

void MaskWriter::add(long frame, const cv::Mat& mask) {
  cv::Mat small;
  if (subsample_ > 1)
    cv::resize(mask, small, size_, 0, 0, cv::INTER_AREA);
  else
    small = mask;
  cv::Mat bits = small >= 128;
  bits /= 255;
  if (!bits.isContinuous()) bits = bits.clone();
  masks_->append<std::uint8_t>(
      std::span<const std::uint8_t>(bits.ptr<std::uint8_t>(), bits.total()));
  const std::int64_t f = frame;
  frames_->append<std::int64_t>(std::span<const std::int64_t>(&f, 1));
}

void MaskWriter::commit() {
  masks_.reset();
  frames_.reset();
  h5_.commit();
}

}  // namespace gd::tracking
