// `track`: leading-edge tracker and splitting-angle fit (Metzger et al., II.A, Figs. 6-7, SM S1).
// Each input is one repetition of an experiment; several are averaged on a common y_h grid
// (with --each: separate experiments, each into its own folder).
#include <cmath>
#include <filesystem>
#include <iostream>

#include "core/batch_outputs.hpp"
#include "core/calibration.hpp"
#include "core/calibration_options.hpp"
#include "core/cli.hpp"
#include "core/error.hpp"
#include "core/leading_edges.hpp"
#include "tracking/track_job.hpp"

using namespace gd::tracking;
using gd::slice_grid_from_string;
using gd::SliceGrid;

namespace {

// Exit status when the footage was tracked and written but α(y_h) could not be fitted.
constexpr int kExitNoFit = 3;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "track: leading edges of a sinking granular droplet and its daughters, the splitting "
      "angle alpha(y_h) = k1*exp(-k2*y_h) + alpha_asym, split events and edge velocities.\n"
      "Each INPUT is one repetition; several are averaged on a common y_h grid and the mean is "
      "fitted; with --each every INPUT is a separate experiment with its own folder in OUT.\n"
      "Exit status: 0 done, 1 error (nothing written; with --each: some input failed, the others "
      "written), 2 usage, 3 tracked and written but alpha(y_h) could not be fitted (no "
      "alpha_asym)."};
  gd::CommonOptions common;
  gd::add_common_options(app, common,
                         "track video.avi --scale 0.39 --fps 50 -o out/\n"
                         "  track run1.avi run2.avi run3.avi --scale 0.39 -o out/   (repetitions)\n"
                         "  track day1.avi day2.avi --each -o out/   (out/day1/, out/day2/)\n"
                         "  track 'frames/%05d.png' --scale 0.39 --fps 50 -o out/ --overlay");
  gd::CalibrationOptions calib;
  calib.add_to(app);
  TrackerSettings s;
  std::vector<std::string> inputs;
  std::string output, white = "otsu", fraction = "otsu", lighting = "front",
                      origin = "bottom-centre";
  std::string mask_file, background_file, slice_grid = "anchored";
  bool overlay = false, fit_without_split = false;
  std::vector<double> fit_range;
  gd::tracking::TrackOptions ropt;
  TrackJob job;

  app.add_option("input", inputs,
                 "footage: video, image folder, pattern (%05d), glob or TIFF stack; "
                 "one per repetition")
      ->required();
  app.add_option("-o,--output", output,
                 "output folder (edges.csv, summary.json, alpha.png, "
                 "trajectories.png, masks.h5)")
      ->required();
  bool each = false;
  app.add_flag("--each", each,
               "each input is a separate experiment: tracked on its own (its own calibration "
               "sidecar), into OUT/<input's name>/; one failing input does not stop the others");
  auto* g = "Segmentation";
  app.add_option("--droplet-particle-mm", s.segmentation.droplet_particle_mm,
                 "droplet particle diameter [mm]")
      ->group(g)
      ->capture_default_str();
  app.add_option("--bulk-particle-mm", s.segmentation.bulk_particle_mm,
                 "bulk (and tracer) particle diameter [mm]")
      ->group(g)
      ->capture_default_str();
  app.add_option("--window", s.segmentation.window_diameters,
                 "white-fraction box side, in bulk particle diameters")
      ->group(g)
      ->capture_default_str();
  app.add_option("--window-mm", s.segmentation.window_mm,
                 "white-fraction box side in mm (instead of --window)")
      ->group(g);
  app.add_option("--white-threshold", white, "intensity of a white pixel: 'otsu' or counts")
      ->group(g)
      ->capture_default_str();
  app.add_option("--fraction-threshold", fraction,
                 "local white fraction of droplet pixels: 'otsu' (kept within 0.25..0.75) or 0..1")
      ->group(g)
      ->capture_default_str();
  app.add_option("--morphology", s.segmentation.morphology_diameters,
                 "opening/closing disc, in bulk particle diameters")
      ->group(g)
      ->capture_default_str();
  app.add_option("--min-area", s.segmentation.min_area_mm2, "smallest droplet fragment [mm^2]")
      ->group(g)
      ->capture_default_str();
  app.add_flag("!--keep-tracers", s.segmentation.remove_tracers,
               "do not erase isolated tracers before the white fraction")
      ->group(g);
  app.add_option("--lighting", lighting,
                 "front (white particles on the black bulk) or back "
                 "(transparent particles against a light background)")
      ->group(g)
      ->capture_default_str();
  // One vocabulary with piv: --mask names what is left out, --roi-mask what is analysed.
  std::string roi_mask_file;
  auto* mask_opt =
      app.add_option("--mask", mask_file, "mask image: non-zero pixels are excluded (as in piv)")
          ->check(CLI::ExistingFile)
          ->group(g);
  app.add_option("--roi-mask", roi_mask_file, "ROI mask image: only non-zero pixels are analysed")
      ->check(CLI::ExistingFile)
      ->excludes(mask_opt)
      ->group(g);
  app.add_option("--background-image,--background", background_file,
                 "background frame subtracted from every frame (--background is the old name: "
                 "in piv it is min|mean)")
      ->check(CLI::ExistingPath)
      ->group(g);
  auto* e = "Leading edges";
  app.add_option("--slice", s.edges.slice_px, "slice width [px] (SM S1: 5)")
      ->group(e)
      ->capture_default_str();
  app.add_option("--slice-grid", slice_grid,
                 "anchored (slices start at the outermost droplet column) or fixed (a grid from "
                 "the image's left border, as the paper divides the bed)")
      ->group(e)
      ->capture_default_str();
  app.add_option("--inset", s.edges.inset_slices,
                 "edges taken this many droplet slices inward from the outermost")
      ->group(e)
      ->capture_default_str();
  app.add_option("--max-jump-mm", s.edges.max_jump_mm, "largest credible edge move per frame [mm]")
      ->group(e)
      ->capture_default_str();
  app.add_option(
         "--origin", origin,
         "origin of alpha: bottom-centre (midway between the initial edges, alpha starts at "
         "180 deg) or centre (centroid of the initial droplet)")
      ->group(e)
      ->capture_default_str();
  app.add_option("--split-persist", s.split_persist_frames,
                 "frames the pieces must stay apart before a split counts")
      ->group(e)
      ->capture_default_str();
  app.add_option("--split-rejoin", s.split_rejoin_frames,
                 "a split whose daughters join again within this many frames is undone (0: "
                 "never)")
      ->group(e)
      ->capture_default_str();
  app.add_option("--band-join", s.band.join_diameters,
                 "parts joined by a band at least this many droplet-particle diameters wide "
                 "are one droplet (no split)")
      ->group(e)
      ->capture_default_str();
  app.add_flag("!--keep-sparse-texture", s.band.close_sparse_texture,
               "do not close the holes of a droplet whose particles are interleaved with bulk "
               "before its band is measured (the call of earlier versions)")
      ->group(e);
  app.add_option("--band-criterion", s.band.criterion_diameters,
                 "band thickness [droplet-particle diameters] whose first crossing summary.json "
                 "reports (Fig. 3: below ~10 the immobilized zone vanishes)")
      ->group(e)
      ->capture_default_str();
  std::string first_droplet;
  app.add_option("--droplet", first_droplet,
                 "which droplet of the first frame to track when it holds several: K (the "
                 "K-th from the left) or 'largest'; without it, several are an error")
      ->group(e);
  app.add_option("--first", ropt.first_frame, "first frame to track")
      ->group(e)
      ->check(gd::non_negative_number());
  long count = -1;
  auto* last_opt = app.add_option("--last", ropt.last_frame, "last frame to track")->group(e);
  app.add_option("--count", count, "number of frames to track from --first (as in frames)")
      ->check(gd::positive_number())
      ->excludes(last_opt)
      ->group(e);
  auto* f = "Fit and velocities";
  app.add_option("--fit-min-points", s.fit.min_points, "fewest points for the alpha(y_h) fit")
      ->group(f)
      ->capture_default_str();
  app.add_option("--fit-range", fit_range, "y_h range to fit 'MIN,MAX' [mm]")
      ->delimiter(',')
      ->expected(2)
      ->group(f);
  app.add_option("--fit-min-decays", s.fit.min_decay_lengths,
                 "decay lengths k2*range the data must span for alpha_asym to count")
      ->group(f)
      ->capture_default_str();
  app.add_flag("--fit-without-split", fit_without_split, "fit alpha(y_h) even when nothing split")
      ->group(f);
  app.add_option("--grid-step-mm", s.fit.grid_step_mm, "common y_h grid step for repetitions [mm]")
      ->group(f)
      ->capture_default_str();
  app.add_option("--min-velocity-frames", s.min_velocity_frames,
                 "fewest frames in the velocity window")
      ->group(f)
      ->capture_default_str();
  auto* o = "Outputs";
  app.add_option("--mask-stride", s.mask_stride, "masks.h5 keeps every n-th frame")
      ->group(o)
      ->capture_default_str();
  app.add_option("--mask-subsample", s.mask_subsample, "masks.h5 subsampling per direction")
      ->group(o)
      ->capture_default_str();
  app.add_flag(
         "--overlay", overlay,
         "also write overlay.avi (lossless FFV1: outline, edges, origin and tracers drawn in)")
      ->group(o);

  bool fit_failed = false;
  std::string fit_status;
  const std::vector<gd::RenamedFlag> renamed{{"--background", "--background-image"}};
  const int rc = gd::run_cli(
      "track", app, argc, argv,
      [&] {
        gd::Provenance prov = gd::Provenance::for_tool("track", argc, argv);
        gd::Calibration cal = calib.resolve(inputs.empty() ? "" : inputs.front());
        s.segmentation.white = Threshold::parse(white, "--white-threshold");
        s.segmentation.fraction = Threshold::parse(fraction, "--fraction-threshold");
        s.segmentation.lighting = lighting_from_string(lighting);
        s.origin = origin_from_string(origin);
        if (first_droplet == "largest") {
          s.first_droplet = -1;
        } else if (!first_droplet.empty()) {
          std::size_t used = 0;
          int k = 0;
          try {
            k = std::stoi(first_droplet, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used != first_droplet.size() || k < 1)
            throw gd::UsageError("--droplet: must be 'largest' or a number from 1, not '" +
                                 first_droplet + "'");
          s.first_droplet = k;
        }
        s.edges.anchored_slices = slice_grid_from_string(slice_grid) == SliceGrid::Anchored;
        s.fit.require_split = !fit_without_split;
        if (fit_range.size() == 2) {
          s.fit.y_min_mm = fit_range[0];
          s.fit.y_max_mm = fit_range[1];
        }
        job.settings = s;
        job.roi_mask = roi_mask_file.empty() ? mask_file : roi_mask_file;
        job.roi_mask_excludes = roi_mask_file.empty() && !mask_file.empty();
        if (count > 0) ropt.last_frame = ropt.first_frame + count - 1;
        job.background = background_file;
        job.overlay = overlay;
        ropt.quiet = common.quiet;
        job.track = ropt;
        s.validate();
        // One experiment: its inputs are repetitions, written to `out`.
        const auto run_one = [&](const std::vector<std::string>& ins, const std::string& out,
                                 const gd::Calibration& c) {
          job.calibration = c;
          job.inputs = ins;
          job.output = out;
          // A missing scale or frame rate is a usage error of this front end: name its flags.
          if (!c.has_scale())
            throw gd::UsageError("--scale (mm per px) is required: particle sizes are in mm");
          TrackJobResult result;
          try {
            result = run_track_job(job, prov);
          } catch (const gd::Error& e) {
            if (e.where() == kSettingFps)
              throw gd::UsageError("--fps is required: " + ins.front() + " carries no frame rate");
            throw;
          }
          const TrackReport& report = result.report;
          const FitResult& fit = report.fit;
          const std::string tag = each ? ins.front() + ": " : "";
          if (fit.converged) {
            std::cout << tag << "alpha_asym = " << fit.alpha_asym_deg << " +- " << fit.alpha_asym_se
                      << " deg, k1 = " << fit.k1_deg << " deg, k2 = " << fit.k2_per_mm
                      << " /mm, R^2 = " << fit.r2 << "\n";
          } else if (report.no_split && s.fit.require_split) {
            std::cout << tag << "no split detected: no splitting angle fitted\n";
          } else {
            fit_failed = true;
            fit_status = fit.status;
            if (each)
              std::cerr << "track: " << out << ": alpha(y_h) fit: " << fit.status
                        << " (edges, plots and masks written; no alpha_asym)\n";
          }
          const VelocitySummary& v = report.velocities;
          // A figure that cannot be computed says why, never a bare nan.
          if (v.valid) {
            std::cout << tag << "v_vert = " << v.v_vert_mm_s << " mm/s, v_hor = " << v.v_hor_mm_s
                      << " mm/s, alpha from velocities = ";
            if (std::isfinite(v.alpha_velocity_deg))
              std::cout << v.alpha_velocity_deg << " deg\n";
            else
              std::cout << "none (" << v.status << ")\n";
          } else {
            std::cout << tag << "velocities: none ("
                      << (v.status.empty() ? "no repetition gave them" : v.status) << ")\n";
          }
          std::cout << tag << "splits: ";
          std::size_t n = 0;
          for (const auto& r : report.repetitions) n += r.splits.size();
          std::cout << n << "; results in " << out << "\n";
        };
        if (!each) {
          run_one(inputs, output, cal);
          return;
        }
        // Every input on its own, into OUT/<name>/, with its own calibration.
        gd::run_each("track", inputs, output, [&](const std::string& in, const std::string& f) {
          run_one({in}, f, calib.resolve(in));
        });
      },
      renamed);
  if (rc == gd::kExitOk && fit_failed) {
    if (each)
      std::cerr << "track: error: " << output
                << ": alpha(y_h) could not be fitted for some inputs (named above; their edges, "
                   "plots and masks are written)\n";
    else
      std::cerr << "track: error: " << output << ": alpha(y_h) fit: " << fit_status
                << " (edges, plots and masks written; no alpha_asym)\n";
    return kExitNoFit;
  }
  return rc;
}
