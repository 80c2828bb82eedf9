#include "piv/piv_job.hpp"

#include <iomanip>
#include <sstream>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/footage_fingerprint.hpp"
#include "core/frame_source.hpp"
#include "core/output_set.hpp"
#include "core/progress.hpp"
#include "piv/field_average.hpp"
#include "piv/field_output.hpp"
#include "piv/field_render.hpp"
#include "piv/field_statistics.hpp"
#include "piv/field_xdmf.hpp"
#include "piv/mat_output.hpp"
#include "piv/piv_mask.hpp"

namespace gd::piv {

namespace {

std::string lower_ext(const std::string& p) {
  std::string e = std::filesystem::path(p).extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

bool is_h5(const std::string& p) {
  const auto e = lower_ext(p);
  return e == ".h5" || e == ".hdf5";
}

bool is_mat(const std::string& p) {
  return lower_ext(p) == ".mat";
}

}  // namespace

void declare_piv_io(const PivJob& job, OutputSet& outputs) {
  std::error_code ec;
  for (const auto& in : job.inputs)
    if (std::filesystem::exists(in, ec)) outputs.add_input(in);
  if (!job.mask_file.empty()) outputs.add_input(job.mask_file);
  for (const auto& o : job.outputs) {
    outputs.declare(o, AtomicPath::Kind::File);
    if (is_h5(o)) outputs.declare(xdmf_path_for(o), AtomicPath::Kind::File);
  }
  if (!job.plot.empty()) outputs.declare(job.plot, AtomicPath::Kind::File);
  if (!job.overlay.empty()) {
    const std::filesystem::path ov(job.overlay);
    outputs.declare(ov, job.overlay.back() == '/' || !ov.has_extension()
                            ? AtomicPath::Kind::Directory
                            : AtomicPath::Kind::File);
  }
}

void check_job(const PivJob& job) {
  if (job.inputs.empty()) throw Error("input", "give two images or one video / sequence");
  if (job.outputs.empty() && job.plot.empty() && job.overlay.empty())
    throw Error("-o", "no output: give -o FILE.h5|FILE.csv, --csv, --plot or --overlay");
  for (const auto& o : job.outputs)
    if (!is_h5(o) && !is_mat(o) && lower_ext(o) != ".csv")
      throw Error(o, "unknown output format (use .h5, .csv or .mat)");
  if (!job.plot.empty() && lower_ext(job.plot) != ".png")
    throw Error(job.plot, "the plot is written as PNG: name it .png");
  if (job.average < 1) throw Error("--average", "must be >= 1");
  if (job.average_all && std::none_of(job.outputs.begin(), job.outputs.end(),
                                      [](const std::string& o) { return is_h5(o) || is_mat(o); }))
    throw Error("--average",
                "'all' writes the mean and RMS into HDF5 or MAT-file outputs: give "
                "-o FILE.h5 or -o FILE.mat");
  if (job.plot_field < 0) throw Error("--plot-field", "must be >= 0");
  if (!(job.speed_max >= 0 && std::isfinite(job.speed_max)))
    throw Error("--speed-max", "must be a finite number >= 0 (0: automatic)");
  validate(job.settings);
  validate(job.preprocess);
  job.calibration.validate("calibration");
}

PivJobSummary run_piv_job(const PivJob& job, Provenance prov) {
  const auto t0 = std::chrono::steady_clock::now();
  check_job(job);
  // Every output is declared before any work: two outputs with one path, an output that is an
  // input, or a target that may not be replaced stop the run here; all land together at the end.
  auto outputs = std::make_shared<OutputSet>(prov.tool.empty() ? "piv" : prov.tool);
  prov.outputs = outputs;
  declare_piv_io(job, *outputs);
  Calibration cal = job.calibration;
  auto src = open_frames(job.inputs, {cal.fps});
  if (!cal.has_fps() && src->fps() > 0) cal.fps = src->fps();
  prov.calibration = cal;
  // Which footage the fields are of, so that validate and zone can refuse a foreign pairing.
  prov.extra[kAttrFootage] = fingerprint_footage(job.inputs, {cal.fps}).to_json();
  const cv::Size size = src->frame_size();

  cv::Mat mask;
  if (!job.mask_file.empty()) mask = read_mask(job.mask_file, size);
  for (const auto& poly : job.mask_polygons)
    add_polygon(mask, size, parse_polygon(poly, "--mask-polygon"));
  const cv::Rect roi = job.roi.empty() ? cv::Rect() : parse_roi(job.roi, size, "--roi");
  const PivEngine engine(size, job.settings, mask, roi);
  // Background subtraction needs the whole sequence first: one extra pass over the frames the
  // selection takes (up to the last pair's B), holding one accumulator, never the frames.
  cv::Mat background;
  if (job.preprocess.background != BackgroundMode::None) {
    const auto& sel = job.selection;
    const long last =
        sel.max_pairs > 0 ? sel.first + (sel.max_pairs - 1 + sel.gap) * sel.stride : -1;
    auto again = open_frames(job.inputs, {cal.fps});
    background =
        sequence_background(*again, job.preprocess.background, sel.first, sel.stride, last);
    if (background.size() != size)
      throw Error(src->name(), "the background differs in size from the first frame");
  }
  const Preprocessor pre(job.preprocess, background);
  const int average = job.average_all ? 1 : job.average;
  nlohmann::json settings = engine.describe();
  settings["gap"] = job.selection.gap;
  settings["stride"] = job.selection.stride;
  settings["first"] = job.selection.first;
  settings["average"] = job.average_all ? nlohmann::json("all") : nlohmann::json(job.average);
  settings["preprocess"] = describe(job.preprocess);
  settings["mask"] = job.mask_file;
  settings["mask_polygons"] = job.mask_polygons;
  settings["threads"] = engine.threads();

  PairStream pairs(*src, job.selection);
  long expected = pairs.expected_pairs();
  if (expected == 0)
    throw Error(src->name(), "not enough frames for one pair (gap " +
                                 std::to_string(job.selection.gap) + ", stride " +
                                 std::to_string(job.selection.stride) + ")");
  Progress progress("piv", expected, job.quiet, "pairs");

  std::vector<std::unique_ptr<FieldH5Output>> h5;
  std::vector<std::unique_ptr<FieldCsvOutput>> csv;
  std::vector<std::unique_ptr<FieldMatOutput>> mat;
  FieldStatistics stats;
  std::vector<double> times;  // per output field, for the XDMF sidecars
  std::unique_ptr<OverlayVideo> video;
  std::optional<VectorField> plot_field;
  cv::Mat plot_frame;
  PivJobSummary sum;
  std::vector<VectorField> block;
  cv::Mat block_frame;
  const double sep = static_cast<double>(job.selection.separation());

  auto emit = [&](VectorField f, const cv::Mat& frame) {
    if (sum.fields == 0) {
      for (const auto& o : job.outputs) {
        if (is_h5(o))
          h5.push_back(std::make_unique<FieldH5Output>(o, prov, f, settings));
        else if (is_mat(o))
          mat.push_back(std::make_unique<FieldMatOutput>(o, prov, f, job.mat_version));
        else
          csv.push_back(std::make_unique<FieldCsvOutput>(o, prov));
      }
      if (!job.overlay.empty())
        // Output fields start every `average` pairs, i.e. every stride·average source frames.
        video = std::make_unique<OverlayVideo>(
            job.overlay,
            cal.has_fps() ? cal.fps / static_cast<double>(job.selection.stride * average) : 10.0,
            job.speed_max, outputs.get());
      sum.nx = f.nx();
      sum.ny = f.ny();
    }
    for (auto& w : h5) w->append(f);
    for (auto& w : csv) w->append(f);
    for (auto& w : mat) w->append(f);
    if (job.average_all) stats.add(f);
    times.push_back(std::isfinite(f.time_s()) ? f.time_s() : static_cast<double>(sum.fields));
    if (video) video->write(frame, f);
    sum.valid += f.count(VectorFlag::Valid);
    sum.replaced += f.count(VectorFlag::Replaced);
    sum.masked += f.count(VectorFlag::Masked);
    sum.failed += f.count(VectorFlag::Failed);
    sum.no_signal += f.count(VectorFlag::NoSignal);
    if (!job.plot.empty() && sum.fields == job.plot_field) {
      plot_field = std::move(f);
      plot_frame = frame;
    }
    ++sum.fields;
  };

  bool first_pair = true;
  while (auto pair = pairs.next()) {
    if (first_pair) sum.particles = estimate_particle_images(pair->a.image, mask);
    first_pair = false;
    VectorField f = job.preprocess.any()
                        ? engine.process(pre.apply(pair->a.image), pre.apply(pair->b.image))
                        : engine.process(pair->a.image, pair->b.image);
    f.calibration = cal;
    f.frame_a = pair->a.index;
    f.frame_b = pair->b.index;
    // The frames' own indices, not the selection's nominal gap: a sequence with a missing
    // file (img00001, img00003) pairs frames two apart (issue 9, defect 9).
    const double pair_sep =
        pair->b.index > pair->a.index ? static_cast<double>(pair->b.index - pair->a.index) : sep;
    f.frame_separation = pair_sep;
    if (pair_sep != 1.0)
      for (std::size_t k = 0; k < f.size(); ++k) {
        f.u[k] /= pair_sep;
        f.v[k] /= pair_sep;
        f.u_sigma[k] /= pair_sep;
        f.v_sigma[k] /= pair_sep;
      }
    if (block.empty()) block_frame = pair->a.image;
    block.push_back(std::move(f));
    if (static_cast<int>(block.size()) == average) {
      emit(average == 1 ? std::move(block.front()) : average_fields(block), block_frame);
      block.clear();
    }
    ++sum.pairs;
    progress.advance();
  }
  progress.finish();
  if (sum.fields == 0)
    throw Error(src->name(), "only " + std::to_string(sum.pairs) +
                                 " pair(s), fewer than --average " + std::to_string(average));
  if (!job.plot.empty()) {
    if (!plot_field)
      throw Error("--plot-field", "there are only " + std::to_string(sum.fields) + " fields");
    plot_field_png(job.plot, plot_frame, *plot_field, job.speed_max, outputs.get());
  }
  if (job.average_all) {
    const FieldMoments moments = stats.result();
    for (auto& w : h5) w->write_moments(moments);
    for (auto& w : mat) w->write_moments(moments);
  }
  for (auto& w : h5) {
    w->commit();
    XdmfFieldFile x;
    x.h5_name = w->path().filename().string();
    x.nx = sum.nx;
    x.ny = sum.ny;
    x.times = times;
    x.calibrated = cal.has_scale();
    x.moments = w->has_moments();
    write_field_xdmf(xdmf_path_for(w->path()), x, outputs.get());
  }
  for (auto& w : csv) w->commit();
  for (auto& w : mat) w->commit();
  if (video) video->commit();
  outputs->commit();
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.warning = piv_warning(sum, job.settings);
  return sum;
}

std::string piv_warning(const PivJobSummary& sum, const PivSettings& s) {
  const double unmasked = static_cast<double>(sum.valid + sum.replaced + sum.failed);
  const double replaced = unmasked > 0 ? (sum.replaced + sum.failed) / unmasked : 0.0;
  const double d = sum.particles.diameter_px;
  const int last = s.windows.back();
  // Particle images beyond ~last/4 px (a 32 px window holds only a few 10 px images) make the peak
  // broad: MATPIV's SNR box (7x7) then sees the peak's own flank, and windows need to hold several
  // particles.
  const bool big = d > std::max(7.0, last / 4.0);
  if (replaced <= 0.2 && !big) return {};
  std::ostringstream w;
  w.precision(2);
  w << "piv: warning: ";
  if (replaced > 0.2) w << std::lround(100 * replaced) << " % of the vectors replaced or failed; ";
  w << "particle images ~" << std::fixed << std::setprecision(1) << d << " px";
  if (sum.particles.density_ppp > 0)
    w << ", " << std::defaultfloat << std::setprecision(2) << sum.particles.density_ppp
      << " per px";
  if (big) {
    w << " (large for " << last << " px windows): try --preset granular (--windows 128,64,64 "
      << "--snr 0)";
  } else {
    w << ": try larger windows (--windows " << 2 * s.windows.front() << "," << s.windows.front()
      << "," << s.windows.front() << "), --snr 0, or a --mask over regions without particles";
  }
  return w.str();
}

}  // namespace gd::piv
