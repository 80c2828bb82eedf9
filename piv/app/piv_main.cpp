// `piv`: particle image velocimetry on an image pair or on footage — MATPIV 1.6.1 'multin'
// multipass by default (docs/architecture.md, PIV), window deformation on request.
#include <malloc.h>
#include <sys/mman.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "core/batch_outputs.hpp"
#include "core/calibration.hpp"
#include "core/calibration_options.hpp"
#include "core/cli.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "piv/piv_job.hpp"

namespace {

std::vector<int> parse_windows(const std::string& text) {
  std::vector<int> w;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw gd::UsageError("--windows: expected window sizes like 64,64,32,32, got '" + text + "'");
    if (v < 8) throw gd::UsageError("--windows: windows must be at least 8 px, got " + item);
    w.push_back(v);
  }
  if (w.empty()) throw gd::UsageError("--windows: give at least one window size");
  return w;
}

void advise_heap_for_huge_pages(std::size_t bytes) {
  // malloc/free on purpose: the block must come from, and go back to, malloc's heap.
  void* p = std::malloc(bytes);
  if (p == nullptr) return;
  constexpr std::uintptr_t kHuge = 2u << 20;
  const auto a = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (e > a) madvise(reinterpret_cast<void*>(a), e - a, MADV_HUGEPAGE);
  std::free(p);
}

}  // namespace

int main(int argc, char** argv) {
  // Each pass allocates frame-sized buffers (deformed images, dense predictor): above glibc's
  // mmap threshold they were mapped and unmapped every pass and their pages faulted in again,
  // a fifth of a Demo3 run's time (perf). Keep such blocks on the heap instead.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // Even on the heap, a 1280×1024 pair touches ~70 MB for the first time: 18,000 page faults, 14 %
  // of its CPU time on a VM (perf). Growing the heap by one block advised for transparent huge
  // pages (the kernel's default is "madvise") and handing it back to malloc makes those faults
  // 2 MB each (bench/RESULTS.md: −18 % CPU on Demo3). Untouched, the block costs nothing.
  advise_heap_for_huge_pages(128 << 20);
  CLI::App app{
      "piv: particle image velocimetry. Windows 64,64,32,32 px at 50 % overlap with symmetric "
      "window deformation, a cubic predictor and one refining pass by default; --offset "
      "integer for MATPIV 1.6.1 'multin' (the paper's method) with its filters.",
      "piv"};
  gd::CommonOptions common;
  gd::add_common_options(
      app, common,
      "piv A.png B.png -o field.h5\n"
      "  piv video.avi --stride 5 --average 3 --scale 0.39 --fps 50 -o out.h5 --plot out.png\n"
      "  piv frames/ --windows 128,64,64 --deform --mask mask.png --csv field.csv\n"
      "  piv day1.avi day2.avi --each -o out/ --plot speed.png   (out/day1/field.h5, "
      "out/day1/speed.png, out/day2/...)");
  gd::CalibrationOptions calib;
  calib.add_to(app, true);
  gd::piv::PivJob job;
  job.settings = gd::piv::deformation_settings();
  std::string windows = "64,64,32,32", correlation = "linear", subpixel = "gaussian",
              interp = "bspline5", pred_interp = "bilinear", pred_corr = "circular", csv;
  bool no_replace = false, matpiv_peak = false;
  app.add_option("input", job.inputs,
                 "two images (A B), or one video, image folder, pattern, glob or TIFF stack")
      ->required();
  app.add_option("-o,--output", job.outputs,
                 "vector fields: .h5 (HDF5, with a ParaView .xdmf beside it), .csv or .mat "
                 "(MATLAB, --mat-version); repeatable");
  std::string mat_version = "5";
  app.add_option("--mat-version", mat_version,
                 "MAT-file version of .mat outputs: 5 (MATLAB, Octave, scipy read it) or 7.3 "
                 "(HDF5 inside, for variables over 2 GiB)")
      ->capture_default_str();
  app.add_option("--csv", csv, "also write the vectors as CSV");
  bool each = false;
  app.add_flag("--each", each,
               "each input is a separate experiment (a video, image folder, pattern or stack), "
               "analysed on its own with its own calibration: -o names a folder, and each input "
               "gets OUT/<name>/field.h5 and the --csv, --plot and --overlay files by their "
               "names");
  app.add_option("--plot", job.plot, "PNG: speed colour-coded with arrows over the frame");
  app.add_option("--plot-field", job.plot_field, "which output field the PNG shows (0 = first)")
      ->capture_default_str();
  app.add_option("--overlay", job.overlay, "overlay video of every field (.avi FFV1, .mp4)");
  app.add_option("--speed-max", job.speed_max,
                 "top of the colour scale for --plot/--overlay (default: automatic)");
  auto* g_piv = "Correlation";
  std::string preset;
  app.add_option("--preset", preset,
                 "granular: --windows 128,64,64 --snr 0 (measured on real bead footage, "
                 "README); explicit flags win")
      ->check(CLI::IsMember({"granular"}))
      ->group(g_piv);
  auto* opt_windows =
      app.add_option("--windows", windows, "window size per pass [px]; one number = one pass")
          ->capture_default_str()
          ->group(g_piv);
  app.add_option("--overlap", job.settings.overlap, "window overlap, 0 <= overlap < 1")
      ->check(CLI::Validator(
          [](std::string& text) {
            double v = -1;
            try {
              v = std::stod(text);
            } catch (const std::exception&) {
            }
            return v >= 0.0 && v < 1.0 ? std::string()
                                       : "must be at least 0 and below 1, got " + text;
          },
          "0..<1"))
      ->capture_default_str()
      ->group(g_piv);
  std::string offset, predictor = "cubic";
  bool deform_flag = false;
  app.add_option("--offset", offset,
                 "how later passes follow the earlier ones: 'deform' (symmetric window "
                 "deformation) or 'integer' (MATPIV's integer offset of window B)")
      ->check(CLI::IsMember({"deform", "integer"}))
      ->group(g_piv);
  app.add_flag("--deform", deform_flag, "same as --offset deform")->group(g_piv);
  app.add_option("--refine", job.settings.refine,
                 "extra deformation passes at the last window size (--offset deform)")
      ->check(CLI::Range(0, 10))
      ->capture_default_str()
      ->group(g_piv);
  auto* opt_nosignal =
      app.add_option("--no-signal", job.settings.no_signal_contrast,
                     "windows whose intensity std is below this fraction of the median window's "
                     "in both frames hold no particles: flagged 4 (no signal), not filled (0: "
                     "off; off with --offset integer unless given)")
          ->check(CLI::Range(0.0, 0.99))
          ->capture_default_str()
          ->group(g_piv);
  bool centre_predictor = false;
  app.add_flag("--predictor-centre", centre_predictor,
               "add the predictor's value at the window centre (OpenPIV, PIVlab) instead of its "
               "window mean")
      ->group(g_piv);
  app.add_option("--predictor", predictor,
                 "interpolation of the deformation predictor between vectors")
      ->check(CLI::IsMember({"cubic", "bilinear"}))
      ->capture_default_str()
      ->group(g_piv);
  app.add_option("--predictor-interp", pred_interp,
                 "image interpolation of the deformations before the last pass")
      ->check(CLI::IsMember({"bspline5", "bspline", "bilinear"}))
      ->capture_default_str()
      ->group(g_piv);
  app.add_option("--predictor-correlation", pred_corr,
                 "correlation of the deformed passes before the last (circular: no zero padding, "
                 "2.25x fewer FFT points; the first and last passes use --correlation)")
      ->check(CLI::IsMember({"linear", "circular"}))
      ->capture_default_str()
      ->group(g_piv);
  app.add_option("--deform-interp", interp,
                 "image interpolation of the last pass's deformation (bspline5: quintic, "
                 "bspline: cubic B-spline)")
      ->check(CLI::IsMember({"bspline5", "bspline", "bilinear"}))
      ->capture_default_str()
      ->group(g_piv);
  app.add_option("--correlation", correlation, "zero-padded linear, or circular")
      ->check(CLI::IsMember({"linear", "circular"}))
      ->capture_default_str()
      ->group(g_piv);
  app.add_option("--subpixel", subpixel, "3-point peak fit in x and y")
      ->check(CLI::IsMember({"gaussian", "parabolic", "centroid"}))
      ->capture_default_str()
      ->group(g_piv);
  app.add_flag("--no-weight-correction", matpiv_peak,
               "fit the subpixel peak on the raw zero-padded correlation, exactly as MATPIV "
               "(biased towards zero by ~2σ²/N)")
      ->group(g_piv);
  auto* g_filt = "Validation (0 switches a test off)";
  auto* opt_pglobal = app.add_option("--pass-global", job.settings.pass_global,
                                     "between passes: reject outside mean ± k·σ (MATPIV globfilt)")
                          ->capture_default_str()
                          ->group(g_filt);
  auto* opt_pnm = app.add_option("--pass-norm-median", job.settings.pass_normalized_median,
                                 "between passes: normalised median test threshold")
                      ->capture_default_str()
                      ->group(g_filt);
  auto* opt_plocal =
      app.add_option("--pass-local", job.settings.pass_local,
                     "between passes: reject beyond the 3x3 median ± k·σ (MATPIV localfilt)")
          ->capture_default_str()
          ->group(g_filt);
  auto& post = job.settings.post;
  auto* opt_snr = app.add_option("--snr", post.snr, "reject SNR below (MATPIV snrfilt)")
                      ->capture_default_str()
                      ->group(g_filt);
  app.add_option("--peak", post.peak, "reject correlation peaks below (MATPIV peakfilt)")
      ->capture_default_str()
      ->group(g_filt);
  auto* opt_global =
      app.add_option("--global", post.global, "reject outside mean ± k·σ (MATPIV globfilt)")
          ->capture_default_str()
          ->group(g_filt);
  app.add_option("--local-median", post.local_median,
                 "reject beyond the 3x3 median ± k·σ (MATPIV localfilt)")
      ->capture_default_str()
      ->group(g_filt);
  app.add_option("--norm-median", post.normalized_median,
                 "normalised median test threshold (Westerweel & Scarano 2005)")
      ->capture_default_str()
      ->group(g_filt);
  app.add_option("--norm-median-eps", post.nm_epsilon, "its noise level ε [px]")
      ->capture_default_str()
      ->group(g_filt);
  app.add_flag("--no-replace", no_replace,
               "leave rejected vectors as failed (NaN) instead of interpolating them")
      ->group(g_filt);
  auto* g_where = "Masks";
  app.add_option("--mask", job.mask_file,
                 "mask image, frame-sized: non-zero pixels excluded (or MATPIV's polymask.mat)")
      ->group(g_where);
  app.add_option("--mask-polygon", job.mask_polygons,
                 "polygon 'x1,y1;x2,y2;...' [px] whose inside is excluded; repeatable")
      ->group(g_where);
  app.add_option("--roi", job.roi, "analyse only x,y,w,h [px]")->group(g_where);
  auto* g_seq = "Sequences";
  app.add_option("--gap", job.selection.gap, "pair each taken frame with the one N taken later")
      ->check(gd::positive_number())
      ->capture_default_str()
      ->group(g_seq);
  app.add_option("--stride", job.selection.stride,
                 "take every N-th frame (phase-lock with the vibration)")
      ->check(gd::positive_number())
      ->capture_default_str()
      ->group(g_seq);
  std::string average = "1";
  app.add_option("--average", average,
                 "average N consecutive fields into one; 'all': every field plus the mean and "
                 "RMS over the whole sequence (HDF5 groups mean/, rms/)")
      ->capture_default_str()
      ->group(g_seq);
  auto* g_pre = "Pre-processing (both frames of every pair, in this order)";
  std::string background = "none";
  app.add_option("--background", background,
                 "min|mean: subtract the sequence's per-pixel minimum or mean (a first pass over "
                 "the frames)")
      ->capture_default_str()
      ->group(g_pre);
  std::optional<int> clahe;
  app.add_option("--clahe", clahe, "CLAHE with tiles of TILE px (PIVlab: 64)")->group(g_pre);
  std::optional<double> highpass;
  app.add_option("--highpass", highpass, "subtract a Gaussian blur of σ SIGMA px (PIVlab: ~5)")
      ->group(g_pre);
  app.add_flag("--cap", job.preprocess.cap,
               "cap intensities at median + 2σ of each image (Shavit et al. 2007)")
      ->group(g_pre);
  app.add_option("--first", job.selection.first, "first frame index")
      ->check(gd::non_negative_number())
      ->capture_default_str()
      ->group(g_seq);
  app.add_option("--pairs,--count", job.selection.max_pairs,
                 "stop after N pairs (--count is the old name: it counts frames in track)")
      ->check(gd::positive_number())
      ->group(g_seq);
  app.add_option("--threads", job.settings.threads, "worker threads (default: all cores)")
      ->check(gd::positive_number())
      ->group(g_piv);

  const std::vector<gd::RenamedFlag> renamed{{"--count", "--pairs"}};
  return gd::run_cli(
      "piv", app, argc, argv,
      [&] {
        if (preset == "granular") {
          if (!opt_windows->count()) windows = "128,64,64";
          if (!opt_snr->count()) job.settings.post.snr = 0;
        }
        job.settings.windows = parse_windows(windows);
        if (deform_flag && offset == "integer")
          throw gd::UsageError("--deform contradicts --offset integer");
        if (deform_flag) offset = "deform";
        if (offset == "integer") {
          // MATPIV's own filters too, except where given on the command line.
          const gd::piv::PivSettings given = job.settings;
          gd::piv::apply_matpiv_filters(job.settings);
          job.settings.deform = false;
          if (opt_global->count()) job.settings.post.global = given.post.global;
          if (opt_pglobal->count()) job.settings.pass_global = given.pass_global;
          if (opt_plocal->count()) job.settings.pass_local = given.pass_local;
          if (opt_pnm->count()) job.settings.pass_normalized_median = given.pass_normalized_median;
          job.settings.no_signal_contrast = opt_nosignal->count() ? given.no_signal_contrast : 0.0;
        }
        job.settings.cubic_predictor = predictor == "cubic";
        job.settings.window_mean_predictor = !centre_predictor;
        job.settings.correlation = correlation == "circular" ? gd::piv::CorrelationMode::Circular
                                                             : gd::piv::CorrelationMode::Linear;
        job.settings.subpixel = subpixel == "parabolic"  ? gd::piv::SubpixelMethod::Parabolic
                                : subpixel == "centroid" ? gd::piv::SubpixelMethod::Centroid
                                                         : gd::piv::SubpixelMethod::Gaussian;
        auto interpolation = [](const std::string& name) {
          return name == "bilinear"   ? gd::piv::ImageInterpolation::Bilinear
                 : name == "bspline5" ? gd::piv::ImageInterpolation::BSpline5
                                      : gd::piv::ImageInterpolation::BSpline;
        };
        job.settings.deform_interpolation = interpolation(interp);
        job.settings.predictor_interpolation = interpolation(pred_interp);
        job.settings.predictor_correlation = pred_corr == "linear"
                                                 ? gd::piv::CorrelationMode::Linear
                                                 : gd::piv::CorrelationMode::Circular;
        job.settings.overlap_weight_correction = !matpiv_peak;
        job.settings.post.replace = !no_replace;
        if (!csv.empty()) job.outputs.push_back(csv);
        if (average == "all") {
          job.average_all = true;
        } else {
          std::size_t used = 0;
          try {
            job.average = std::stoi(average, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used == 0 || used != average.size() || job.average < 1)
            throw gd::Error("--average", "expected a number >= 1 or 'all', got '" + average + "'");
        }
        job.preprocess.background = gd::piv::parse_background(background);
        if (clahe) {
          if (*clahe < 8)
            throw gd::Error("--clahe",
                            "the tile size must be at least 8 px, got " + std::to_string(*clahe));
          job.preprocess.clahe_tile = *clahe;
        }
        if (highpass) {
          if (!(*highpass > 0 && std::isfinite(*highpass)))
            throw gd::Error("--highpass", "σ must be a finite number of px > 0, got " +
                                              gd::format_number(*highpass));
          job.preprocess.highpass_sigma = *highpass;
        }
        job.quiet = common.quiet;
        job.mat_version = gd::parse_mat_version(mat_version);
        const gd::Provenance prov = gd::Provenance::for_tool("piv", argc, argv);
        auto run_one = [&](gd::piv::PivJob& j, const std::string& tag) {
          const auto sum = gd::piv::run_piv_job(j, prov);
          if (!sum.warning.empty()) std::cerr << tag << sum.warning << "\n";
          if (common.quiet) return;
          const double n = static_cast<double>(sum.valid + sum.replaced + sum.masked + sum.failed +
                                               sum.no_signal);
          std::cerr << "piv: " << tag << sum.fields << " field(s) of " << sum.nx << "x" << sum.ny
                    << " vectors from " << sum.pairs << " pair(s) in " << sum.seconds
                    << " s; valid " << 100.0 * sum.valid / n << " %, replaced "
                    << 100.0 * sum.replaced / n << " %, masked " << 100.0 * sum.masked / n
                    << " %, failed " << 100.0 * sum.failed / n << " %, no signal "
                    << 100.0 * sum.no_signal / n << " %\n";
        };
        if (!each) {
          job.calibration = calib.resolve(job.inputs.empty() ? "" : job.inputs.front());
          run_one(job, "");
          return;
        }
        // Separate experiments: the -o folder holds one folder per input.
        if (job.outputs.size() != (csv.empty() ? 1u : 2u))
          throw gd::UsageError("--each: give one output folder with -o");
        const std::string folder = job.outputs.front();
        namespace fs = std::filesystem;
        for (const char* ext : {".h5", ".hdf5", ".csv", ".mat"})
          if (fs::path(folder).extension() == ext)
            throw gd::UsageError(
                "--each: -o names a folder (each input gets its own field.h5 "
                "in it), not a " +
                std::string(ext) + " file: " + folder);
        auto inside = [](const std::string& dir, const std::string& file) {
          return file.empty() ? file : (fs::path(dir) / fs::path(file).filename()).string();
        };
        gd::run_each("piv", job.inputs, folder, [&](const std::string& in, const std::string& f) {
          gd::piv::PivJob j = job;
          j.inputs = {in};
          j.outputs = {(fs::path(f) / "field.h5").string()};
          if (!csv.empty()) j.outputs.push_back(inside(f, csv));
          j.plot = inside(f, job.plot);
          j.overlay = inside(f, job.overlay);
          j.calibration = calib.resolve(in);
          std::error_code ec;
          const bool made = fs::create_directories(f, ec);
          if (ec) throw gd::Error(f, "cannot make the output folder: " + ec.message());
          try {
            run_one(j, in + ": ");
          } catch (...) {
            if (made && fs::is_empty(f, ec)) fs::remove(f, ec);
            throw;
          }
        });
      },
      renamed);
}
