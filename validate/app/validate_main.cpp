// `validate`: simulated against real footage, metric by metric, with a report (docs/validate.md).
#include <cmath>
#include <iostream>
#include <optional>

#include "core/calibration.hpp"
#include "core/cli.hpp"
#include "core/error.hpp"
#include "validate/validate_job.hpp"

using namespace gd::validate;

namespace {

// Exit status when the report was written and at least one metric or fact disagrees, with
// --fail-on-disagree.
constexpr int kExitDisagree = 4;

struct SideOptions {
  std::vector<std::string> inputs, piv;
  std::string calibration;
  std::optional<double> scale, fps;
  void add(CLI::App& app, const std::string& name) {
    const std::string g = "Sides";
    app.add_option("--" + name, inputs,
                   "a " + name +
                       " repetition: track output folder, case folder (track/, "
                       "field.h5) or footage; repeatable")
        ->group(g);
    app.add_option("--" + name + "-piv", piv, "PIV field file of each " + name + " input")
        ->group(g);
    app.add_option("--" + name + "-calibration", calibration,
                   "calibration TOML of the " + name + " footage (mm_per_px, fps, ...)")
        ->check(CLI::ExistingFile)
        ->group(g);
    app.add_option("--" + name + "-scale", scale, "mm per px of the " + name + " footage")
        ->group(g);
    app.add_option("--" + name + "-fps", fps, "frame rate of the " + name + " footage")->group(g);
  }
  void apply(SideSpec& s) const {
    s.inputs.insert(s.inputs.end(), inputs.begin(), inputs.end());
    s.piv_files = piv;
    if (!calibration.empty() || scale || fps) {
      gd::Calibration c =
          calibration.empty() ? gd::Calibration{} : gd::Calibration::from_toml(calibration);
      if (scale) c.mm_per_px = *scale;
      if (fps) c.fps = *fps;
      c.validate(calibration.empty() ? "--" + s.name + "-scale" : calibration);
      s.calibration = c;
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "validate: simulation against experiment, metric by metric (mask IoU, leading-edge "
      "trajectories, alpha(y_h), alpha_asym, splits, velocities, PIV near the droplet), and one "
      "case against the paper's published observations (--paper). Writes a report folder "
      "(index.html, metrics.json, plots/, frames/).\nExit status: 0 report written, 1 error "
      "(nothing written), 2 usage, 4 with --fail-on-disagree when something disagrees.",
      "validate"};
  gd::CommonOptions common;
  gd::add_common_options(
      app, common,
      "validate sim_out/ real_out/ -o report/\n"
      "  validate --simulation sim.avi --simulation-scale 0.39 --experiment run1.avi "
      "--experiment run2.avi --experiment-calibration lab.toml -o report/\n"
      "  validate --paper fig1 sim_case/ -o paper_report/");
  std::vector<std::string> positional;
  SideOptions sim, exp;
  ValidateJob job;
  std::string tolerances, time_origin = "start", space_origin = "droplet";
  bool fail_on_disagree = false, no_piv = false;
  app.add_option("sides", positional,
                 "SIMULATION [EXPERIMENT]: one input of each side (as --simulation, --experiment)")
      ->expected(0, 2)
      ->type_name("PATH");
  sim.add(app, "simulation");
  exp.add(app, "experiment");
  app.add_option("-o,--output", job.output, "report folder")->required();
  app.add_option("--paper", job.paper_preset,
                 "check the simulation case against the published facts of a preset, by its "
                 "`sim presets` name (fig1, fig3, fig4_mu03, fig4_mu0, fig5a..fig5f, "
                 "small-droplet; paper_bed = fig1)");
  app.add_option("--tolerances", tolerances,
                 "TOML file of metric tolerances (validate/default_tolerances.toml lists them)")
      ->check(CLI::ExistingFile);
  app.add_flag("--fail-on-disagree", fail_on_disagree, "exit 4 when a metric or fact disagrees");
  const std::string ga = "Alignment";
  app.add_option(
         "--time-origin", time_origin,
         "start (first frame), motion (first droplet motion of --motion-threshold-mm) or footage "
         "(the times as recorded)")
      ->group(ga)
      ->capture_default_str();
  app.add_option("--motion-threshold-mm", job.align.motion_threshold_mm,
                 "travel that counts as the first motion [mm]")
      ->group(ga)
      ->capture_default_str();
  app.add_option("--space-origin", space_origin,
                 "droplet (the initial droplet's alpha origin) or calibration (its origin_px)")
      ->group(ga)
      ->capture_default_str();
  app.add_option("--dt", job.align.dt_s, "common time step [s] (0: the coarser frame interval)")
      ->group(ga)
      ->capture_default_str();
  app.add_option("--y-step-mm", job.align.y_step_mm, "common y_h grid step [mm]")
      ->group(ga)
      ->capture_default_str();
  const std::string gf = "Analysis of footage (the same for both sides)";
  app.add_option("--piv-windows", job.analysis.piv.windows, "PIV window sizes, one per pass")
      ->delimiter(',')
      ->group(gf);
  app.add_option("--piv-stride", job.analysis.piv_stride, "PIV: every n-th frame")
      ->group(gf)
      ->capture_default_str();
  app.add_option("--piv-average", job.analysis.piv_average, "PIV: fields averaged per output")
      ->group(gf)
      ->capture_default_str();
  app.add_flag("--no-piv", no_piv, "do not run PIV on footage")->group(gf);
  app.add_option("--droplet-particle-mm", job.analysis.tracker.segmentation.droplet_particle_mm,
                 "droplet particle diameter [mm]")
      ->group(gf)
      ->capture_default_str();
  app.add_option("--bulk-particle-mm", job.analysis.tracker.segmentation.bulk_particle_mm,
                 "bulk particle diameter [mm]")
      ->group(gf)
      ->capture_default_str();

  ValidateResult res;
  const int rc = gd::run_cli("validate", app, argc, argv, [&] {
    const gd::Provenance prov = gd::Provenance::for_tool("validate", argc, argv);
    if (!positional.empty()) job.simulation.inputs.push_back(positional[0]);
    if (positional.size() > 1) job.experiment.inputs.push_back(positional[1]);
    sim.apply(job.simulation);
    exp.apply(job.experiment);
    if (job.simulation.inputs.empty())
      throw gd::UsageError("give the simulation side (SIMULATION or --simulation)");
    if (job.experiment.inputs.empty() && job.paper_preset.empty())
      throw gd::UsageError("give the experiment side (EXPERIMENT or --experiment) or --paper");
    job.align.time = time_origin_from_string(time_origin);
    job.align.space = space_origin_from_string(space_origin);
    if (!(job.align.y_step_mm > 0)) throw gd::Error("--y-step-mm", "must be > 0");
    if (!(job.align.dt_s >= 0)) throw gd::Error("--dt", "must be ≥ 0");
    if (!tolerances.empty()) job.tolerances = Tolerances::from_toml(tolerances);
    job.analysis.run_piv = !no_piv;
    job.quiet = common.quiet;
    res = run_validate_job(job, prov);
    int n[3] = {0, 0, 0};
    for (const auto& m : res.metrics) {
      ++n[static_cast<int>(m.verdict)];
      std::cout << m.id << ": " << to_string(m.verdict);
      if (std::isfinite(m.value))
        std::cout << " (" << m.value << (m.unit == "1" ? "" : " " + m.unit) << ", tolerance "
                  << m.tolerance
                  << (m.detail.contains("null")
                          ? " from the " + m.detail["null"]["source"].get<std::string>() + " spread"
                          : std::string())
                  << ")";
      if (m.verdict == Verdict::NotComparable) std::cout << ": " << m.reason;
      std::cout << "\n";
    }
    for (const auto& f : res.facts) {
      ++n[static_cast<int>(f.verdict)];
      std::cout << f.id << ": " << to_string(f.verdict) << " ("
                << (f.observed.empty() ? f.reason : f.observed) << ")\n";
    }
    std::cout << n[0] << " agree, " << n[1] << " disagree, " << n[2]
              << " not comparable; report: " << job.output << "/index.html\n";
  });
  if (rc == gd::kExitOk && fail_on_disagree) {
    for (const auto& m : res.metrics)
      if (m.verdict == Verdict::Disagree) return kExitDisagree;
    for (const auto& f : res.facts)
      if (f.verdict == Verdict::Disagree) return kExitDisagree;
  }
  return rc;
}
