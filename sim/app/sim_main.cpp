// `sim`: the simulator of the vibro-fluidized bed (CFD-DEM). Subcommands: run (a scenario to a
// run file, or --resume an interrupted one), prepare (only the packing), check (validate a
// scenario and show what it resolves to), umf (minimum fluidization velocity by a sweep), sweep
// (campaigns of runs: locally N at a time or as a Slurm array, docs/sweep.md).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "core/cli.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/output_set.hpp"
#include "sim/dem/materials.hpp"
#include "sim/gas/gas_grid.hpp"
#include "sim/io/run_estimate.hpp"
#include "sim/io/run_store.hpp"
#include "sim/io/runner.hpp"
#include "sim/io/umf_cache.hpp"
#include "sim/io/umf_sweep.hpp"
#include "sim/parallel/communicator.hpp"
#include "sim/render/camera_options.hpp"
#include "sim/render/live_render.hpp"
#include "sim/scene/packing.hpp"
#include "sim/scene/scenario.hpp"
#include "sim/sweep/slurm_script.hpp"
#include "sim/sweep/sweep_runner.hpp"
#include "sim/sweep/sweep_spec.hpp"

namespace fs = std::filesystem;

namespace {

fs::path default_cache_dir() {
  if (const char* d = std::getenv("GD_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return fs::path(x) / "granudrop" / "packings";
  if (const char* h = std::getenv("HOME"); h && *h)
    return fs::path(h) / ".cache" / "granudrop" / "packings";
  return {};
}

fs::path cache_dir(const gd::sim::Scenario& sc, const std::string& cli_dir, bool no_cache) {
  if (no_cache || !sc.packing.cache) return {};
  if (!cli_dir.empty()) return cli_dir;
  if (!sc.packing.cache_dir.empty()) {
    fs::path p = sc.packing.cache_dir;
    if (p.is_relative()) p = fs::path(sc.file).parent_path() / p;
    return p;
  }
  return default_cache_dir();
}

void check_h5_name(const std::string& out) {
  const std::string ext = fs::path(out).extension().string();
  if (ext != ".h5" && ext != ".hdf5")
    throw gd::UsageError(out + ": the output must be an HDF5 file (.h5)");
}

nlohmann::json summary(const gd::sim::Scenario& sc) {
  using namespace gd::sim;
  nlohmann::json j;
  j["file"] = sc.file;
  j["box_m"] = {sc.box.width, sc.box.height, sc.box.thickness};
  j["dt_s"] = sc.dt;
  j["duration_s"] = sc.duration;
  j["steps"] = sc.steps;
  j["snapshot_every_steps"] = sc.output.snapshot_every;
  j["checkpoint_every_steps"] = sc.output.checkpoint_every;
  j["vibration"] = {{"amplitude_m", sc.vibration.amplitude},
                    {"frequency_hz", sc.vibration.frequency},
                    {"gamma", sc.g > 0 ? sc.vibration.gamma(sc.g) : 0.0}};
  const Materials m = sc.materials();
  for (int i = 0; i < m.count(); ++i) {
    const ParticleType& t = m.type(i);
    j["types"][t.name] = {{"diameter_m", t.diameter},
                          {"density", t.density},
                          {"youngs_modulus_pa", t.youngs_modulus},
                          {"poisson_ratio", t.poisson_ratio},
                          {"restitution", t.restitution},
                          {"friction", t.friction},
                          {"rayleigh_time_s", rayleigh_time(t)}};
    for (int k = 0; k < m.count(); ++k)
      j["pairs"][t.name + "-" + m.type(k).name] = {{"restitution", m.pair(i, k).restitution},
                                                   {"friction", m.pair(i, k).mu}};
  }
  j["walls_type"] = m.type(sc.wall_type).name;
  j["skin_m"] = sc.skin;
  j["packing_height_m"] = sc.packing.height;
  j["droplet"] = {{"enabled", sc.droplet.enabled},
                  {"size_m", sc.droplet.size},
                  {"bottom_m", sc.packing.height - sc.droplet.depth},
                  {"center_x_m", sc.droplet.center_x}};
  j["gas"] = {{"model", sc.gas.model}};
  if (sc.gas.model != "none") {
    const GasGrid g =
        grid_covering(sc.box.width, sc.box.height, sc.box.thickness, sc.gas.cell_size);
    j["gas"]["U_m_s"] = sc.gas.U;
    j["gas"]["cells"] = {g.nx, g.ny, g.nz};
    j["gas"]["drag"] = sc.gas.drag;
    j["gas"]["void_fraction"] = sc.gas.void_fraction;
    j["gas"]["eps_clamp"] = sc.gas.eps_clamp;
    j["gas"]["coupling_interval_steps"] = sc.gas.coupling_interval > 0
                                              ? sc.gas.coupling_interval
                                              : static_cast<int>(std::lround(sc.gas.dt / sc.dt));
  }
  return j;
}

// The preset folder: $GD_PRESETS_DIR, else the source tree's sim/scene/presets.
fs::path presets_dir() {
  if (const char* d = std::getenv("GD_PRESETS_DIR"); d && *d) return d;
  return GD_PRESETS_DIR;
}

// A preset's name where a scenario file is asked for (`sim check fig1`): the preset's file, in
// the spellings the other tools use too (validate's `fig4-mu0.3` is `fig4_mu03`). A path, or a
// name that is a file here, is left as it is.
std::string scenario_or_preset(const std::string& arg) {
  std::error_code ec;
  if (arg.empty() || arg.find('/') != std::string::npos || fs::exists(arg, ec)) return arg;
  std::string key = fs::path(arg).extension() == ".toml" ? fs::path(arg).stem().string() : arg;
  std::replace(key.begin(), key.end(), '-', '_');
  key.erase(std::remove(key.begin(), key.end(), '.'), key.end());
  std::transform(key.begin(), key.end(), key.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const fs::path preset = presets_dir() / (key + ".toml");
  return fs::is_regular_file(preset, ec) ? preset.string() : arg;
}

// One line per preset: its name and the first line of its leading comment.
void list_presets(std::ostream& out) {
  const fs::path dir = presets_dir();
  if (!fs::is_directory(dir)) throw gd::Error(dir.string(), "no preset folder here");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line, title;
    while (std::getline(in, line) && line.rfind("#", 0) == 0)
      if (title.empty())
        title = line.substr(line.find_first_not_of("# ") == std::string::npos
                                ? line.size()
                                : line.find_first_not_of("# "));
    out << f.stem().string()
        << std::string(f.stem().string().size() < 12 ? 12 - f.stem().string().size() : 1, ' ')
        << title << "  (" << f.string() << ")\n";
  }
}

// Γ = A(2πf)²/g (II.A): below 1 the container never pulls the bed off its floor, and without
// gas nothing else moves it, so the run would only show a bed at rest.
void warn_if_still(const gd::sim::Scenario& sc) {
  if (sc.gas_model != "none" || !(sc.g > 0)) return;
  const double gamma = sc.vibration.gamma(sc.g);
  if (gamma < 1)
    std::cerr << "sim: warning: " << sc.file << ": vibration strength Γ = A(2πf)²/g = " << gamma
              << " < 1 and no gas (gas.model = \"none\"): the bed will show no motion once "
                 "settled\n";
}

struct SweepCli {
  std::string file, dir, status, time, launcher;
  std::vector<std::string> run_job;  // DIR K
  int jobs = 0, ntasks = 0;
  bool slurm = false, check = false;
};

// `sim sweep`: validates the whole sweep before anything is written or run.
int sweep_command(const SweepCli& c, int threads, bool quiet, const gd::Provenance& prov) {
  namespace sw = gd::sim::sweep;
  sw::RunOptions opt;
  opt.jobs = c.jobs > 0 ? c.jobs : 1;
  opt.threads = threads;
  opt.quiet = quiet;
  try {
    opt.launcher = sw::launcher_words(c.launcher);
  } catch (const gd::Error& e) {
    throw gd::UsageError(e.what());
  }
  opt.packing_cache = [](const std::string& text) -> fs::path {
    const auto sc = gd::sim::parse_scenario(text, "scenario.toml");
    if (sc.packing.method != gd::sim::PackingMethod::Pour) return {};
    const fs::path d = cache_dir(sc, "", false);
    return d.empty() ? fs::path() : gd::sim::packing_cache_file(sc, d);
  };
  const bool building = !c.file.empty() || !c.dir.empty() || c.slurm || c.check;
  if (!c.status.empty()) {
    if (building || !c.run_job.empty())
      throw gd::UsageError("sweep --status DIR takes no sweep file, -o, --slurm or --run-job");
    const auto m = sw::read_manifest(c.status);
    sw::print_status(std::cout, c.status, m);
    return 0;
  }
  if (!c.run_job.empty()) {
    if (building) throw gd::UsageError("sweep --run-job DIR K takes no sweep file, -o or --slurm");
    const std::string& k = c.run_job[1];
    if (k.empty() || k.find_first_not_of("0123456789") != std::string::npos || k.size() > 9)
      throw gd::UsageError("--run-job " + c.run_job[0] + " " + k +
                           ": the job number must be a whole number (0, 1, ...)");
    const auto m = sw::read_manifest(c.run_job[0]);
    return sw::run_job(c.run_job[0], m, std::stoul(k), opt);
  }
  if (c.file.empty())
    throw gd::UsageError("sweep: give a sweep file (or --status DIR, or --run-job DIR K)");
  if (!c.time.empty() && !c.slurm) throw gd::UsageError("--time goes with --slurm");
  if (c.ntasks > 0 && !c.slurm) throw gd::UsageError("--ntasks goes with --slurm");
  if (!c.time.empty()) sw::check_slurm_time(c.time);
  sw::Spec spec;
  try {
    spec = sw::load_spec(c.file, presets_dir());
  } catch (const gd::Error& e) {
    throw gd::UsageError(e.what());
  }
  if (c.check) {
    if (!c.dir.empty() || c.slurm)
      throw gd::UsageError("--check writes nothing: give no -o or --slurm");
    std::cout << spec.jobs.size() << " jobs of " << c.file << " (sweep " << spec.hash << ")\n";
    for (std::size_t i = 0; i < spec.jobs.size(); ++i) {
      const auto& j = spec.jobs[i];
      std::cout << i << "  " << j.name << "  " << j.base_file.string();
      for (const auto& o : j.overrides) std::cout << "  --set " << o;
      std::cout << "\n";
    }
    return 0;
  }
  if (c.dir.empty()) throw gd::UsageError("sweep: give the sweep folder with -o DIR");
  const auto m = sw::prepare_sweep_dir(spec, c.dir, prov);
  if (c.slurm) {
    sw::SlurmOptions so;
    so.sim = fs::read_symlink("/proc/self/exe");
    so.max_parallel = c.jobs;
    so.cpus_per_task = threads > 0 ? threads : 1;
    so.time = c.time;
    so.ntasks = c.ntasks > 0 ? c.ntasks : 1;
    so.launcher = c.launcher;
    const fs::path script = sw::write_slurm_script(c.dir, m, so);
    if (!quiet)
      std::cerr << "sim: " << script.string() << ": " << m.jobs.size()
                << " array tasks; submit with `sbatch " << script.string() << "`\n";
    return 0;
  }
  return sw::run_local(c.dir, m, opt);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sim: simulator of the vibro-fluidized bed (DEM: Hertz–Mindlin as LIGGGHTS)"};
  app.require_subcommand(1);
  app.fallthrough();
  gd::CommonOptions common;
  gd::add_common_options(app, common,
                         "sim run sim/scene/presets/paper_bed.toml -o run.h5 --set run.duration=2\n"
                         "  sim run --resume run.h5          (after a crash, SIGINT or SIGTERM)\n"
                         "  sim run --resume run.h5 --until 5   (continue a run to t = 5 s)\n"
                         "  sim check scenario.toml          (validate, print the resolved setup)\n"
                         "  sim sweep sweep.toml -o DIR --jobs 2   (a campaign, docs/sweep.md)");
  int threads = 0;
  app.add_option("--threads", threads,
                 "OpenMP threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(0, 4096));

  std::string scenario_path, output, resume, cli_cache;
  std::vector<std::string> sets;
  bool no_cache = false;

  CLI::App* run = app.add_subcommand("run", "run a scenario, or resume an interrupted run");
  run->add_option("scenario", scenario_path,
                  "scenario TOML file, or a preset's name (sim presets)");
  run->add_option("-o,--output", output,
                  "run file to write (.h5; an .xdmf sidecar goes beside it)");
  run->add_option("--resume", resume, "continue the interrupted run that writes this file");
  double until = 0;
  run->add_option("--until", until,
                  "with --resume: continue to this simulated time [s], also a complete run (its "
                  "snapshots are those of one run to that time)")
      ->check(CLI::PositiveNumber);
  run->add_option("--set", sets, "override a scenario key: --set run.duration=2 (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_option("--cache-dir", cli_cache,
                  "folder of prepared packings (default: ~/.cache/granudrop/packings)");
  run->add_flag("--no-cache", no_cache, "prepare the packing afresh and do not store it");

  CLI::App* prep =
      app.add_subcommand("prepare", "prepare a scenario's packing (II.B.2) and write it");
  prep->add_option("scenario", scenario_path,
                   "scenario TOML file, or a preset's name (sim presets)")
      ->required();
  prep->add_option("-o,--output", output, "packing file to write (.h5)")->required();
  prep->add_option("--set", sets, "override a scenario key (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  prep->add_option("--cache-dir", cli_cache, "folder of prepared packings");
  prep->add_flag("--no-cache", no_cache, "do not read or store the packing cache");

  std::string peek_run;
  CLI::App* peek = app.add_subcommand(
      "peek", "the snapshots a running or interrupted run has committed so far, as a run file");
  peek->add_option("run", peek_run, "the run's output (RUN.h5; its RUN.h5.parts is read)")
      ->required();
  peek->add_option("-o,--output", output, "run file to write (.h5)")->required();

  CLI::App* check =
      app.add_subcommand("check", "validate a scenario and print what it resolves to (JSON)");
  check
      ->add_option("scenario", scenario_path,
                   "scenario TOML file, or a preset's name (sim presets)")
      ->required();
  check->add_option("--set", sets, "override a scenario key (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  check->add_option("--cache-dir", cli_cache,
                    "folder of prepared packings, Umf entries and the machine calibration");
  check->add_flag("--no-cache", no_cache, "read and write no cache (calibrates afresh)");
  bool no_estimate = false;
  check->add_flag("--no-estimate", no_estimate,
                  "no wall-time and memory estimate (skips the machine calibration)");

  CLI::App* umf = app.add_subcommand(
      "umf", "minimum fluidization velocity of a scenario's bed by a defluidization sweep");
  umf->add_option("scenario", scenario_path,
                  "scenario TOML file or preset name (gas.model = \"vans\")")
      ->required();
  umf->add_option("-o,--output", output, "table of the sweep to write (.csv)")->required();
  std::string umf_plot;
  umf->add_option("--plot", umf_plot, "also plot Δp(U) to this PNG");
  gd::sim::UmfOptions umf_opt;
  umf->add_option("--u-max", umf_opt.u_max, "first (highest) superficial velocity [m/s]")
      ->capture_default_str();
  umf->add_option("--u-min", umf_opt.u_min, "last (lowest) superficial velocity [m/s]")
      ->capture_default_str();
  umf->add_option("--points", umf_opt.points, "number of velocities")->capture_default_str();
  umf->add_option("--relax", umf_opt.relax, "seconds simulated at each velocity")
      ->capture_default_str();
  umf->add_option("--set", sets, "override a scenario key (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  umf->add_option("--cache-dir", cli_cache, "folder of prepared packings");
  umf->add_flag("--no-cache", no_cache, "prepare the packing afresh and do not store it");
  // The camera (docs/rendering.md): `sim render run.h5 -o clip.avi`, `sim run ... --render`.
  gd::sim::render::CameraCli cam_run, cam_render;
  std::string render_out;
  run->add_option("--render", render_out,
                  "also film the run while it runs (.avi, .mp4, .tif or a folder); camera options "
                  "as for `sim render`");
  gd::sim::render::add_camera_options(run, cam_run);
  std::string render_run_file;
  CLI::App* rend =
      app.add_subcommand("render", "film a run file like the lab camera (and its ground truth)");
  rend->add_option("run", render_run_file, "run file (.h5)")->required();
  rend->add_option("-o,--output", cam_render.clip.output,
                   "clip to write: .avi (FFV1), .mp4, .tif stack, or a folder of PNGs")
      ->required();
  gd::sim::render::add_camera_options(rend, cam_render);

  CLI::App* presets = app.add_subcommand(
      "presets", "list the scenario presets (the paper's figures) with one line each");

  SweepCli sweep_cli;
  CLI::App* swp = app.add_subcommand(
      "sweep", "a campaign of runs (a grid or cases x repetitions) locally or as a Slurm array");
  swp->add_option("sweep", sweep_cli.file, "sweep file (TOML, docs/sweep.md)");
  swp->add_option("-o,--output", sweep_cli.dir,
                  "sweep folder: new, empty, or this sweep file's earlier folder (continued)");
  swp->add_option("--jobs", sweep_cli.jobs,
                  "runs at a time (default 1; threads each: cores / N unless --threads); with "
                  "--slurm the array's %max")
      ->check(CLI::Range(1, 100000));
  swp->add_flag("--slurm", sweep_cli.slurm,
                "write DIR/sweep.slurm (an sbatch array, one task per job) and run nothing");
  swp->add_option("--time", sweep_cli.time, "with --slurm: each task's limit (e.g. 12:00:00)");
  swp->add_option("--launcher", sweep_cli.launcher,
                  "run each job under this command, e.g. \"mpirun -np 4\" (one run over 4 MPI "
                  "ranks, docs/parallel.md), or \"srun\" with --slurm");
  swp->add_option("--ntasks", sweep_cli.ntasks,
                  "with --slurm: MPI ranks per array task (#SBATCH --ntasks; use with "
                  "--launcher srun)")
      ->check(CLI::Range(1, 100000));
  swp->add_option("--status", sweep_cli.status, "show the state of every job of a sweep folder");
  swp->add_option("--run-job", sweep_cli.run_job,
                  "DIR K: run job K of a sweep folder alone (what a Slurm array task does)")
      ->expected(2);
  swp->add_flag("--check", sweep_cli.check,
                "expand and validate the sweep file and list its jobs; write nothing");

  int exit_code = 0;
  // `sim run` under mpirun/srun: one run decomposed over the ranks (docs/parallel.md).
  std::optional<gd::sim::MpiSession> mpi;
  const int rc = gd::run_cli("sim", app, argc, argv, [&] {
    if (threads > 0) omp_set_num_threads(threads);
    scenario_path = scenario_or_preset(scenario_path);
    gd::Provenance prov = gd::Provenance::for_tool("sim", argc, argv);
    if (*check) {
      const auto sc = gd::sim::load_scenario(scenario_path, sets);
      warn_if_still(sc);
      auto j = summary(sc);
      const fs::path cdir = cache_dir(sc, cli_cache, no_cache);
      const auto umf_rec = gd::sim::peek_umf(sc, cdir);
      if (sc.gas.model != "none") gd::sim::add_umf_json(j["gas"], umf_rec);
      if (!no_estimate) {
        const fs::path cal_dir =
            no_cache ? fs::path() : (cli_cache.empty() ? default_cache_dir() : fs::path(cli_cache));
        const auto est = gd::sim::estimate_run(sc, cdir, umf_rec,
                                               gd::sim::calibrate_machine(cal_dir, common.quiet));
        j["estimate"] = gd::sim::estimate_json(est);
        if (!common.quiet) std::cerr << gd::sim::describe_estimate(est);
      }
      std::cout << j.dump(2) << "\n";
      return;
    }
    if (*umf) {
      if (fs::path(output).extension() != ".csv")
        throw gd::UsageError(output + ": the output must be a .csv table");
      if (!umf_plot.empty() && fs::path(umf_plot).extension() != ".png")
        throw gd::UsageError(umf_plot + ": the plot must be a .png");
      // The sweep sets U itself, so a scenario written for it needs none: one without gas.U or
      // gas.U_over_Umf (in the file or a --set) gets the sweep's first velocity.
      std::vector<std::string> umf_sets = sets;
      {
        bool has_u = false;
        for (const auto& st : sets)
          has_u |= st.rfind("gas.U=", 0) == 0 || st.rfind("gas.U_over_Umf=", 0) == 0;
        try {
          const toml::table t = toml::parse_file(scenario_path);
          has_u |= t["gas"]["U"] || t["gas"]["U_over_Umf"];
        } catch (const toml::parse_error&) {
          has_u = true;  // load_scenario names the syntax error
        }
        if (!has_u) umf_sets.push_back("gas.U=" + gd::format_number(umf_opt.u_max));
      }
      const auto sc = gd::sim::load_scenario(scenario_path, umf_sets);
      // The table and the plot land together or not at all, and are checked before the sweep.
      prov.outputs = std::make_shared<gd::OutputSet>("sim");
      prov.outputs->add_input(scenario_path);
      prov.outputs->declare(output, gd::AtomicPath::Kind::File);
      if (!umf_plot.empty()) prov.outputs->declare(umf_plot, gd::AtomicPath::Kind::File);
      // The scenario's [umf] keys (what gas.Umf = "measure" sweeps with) unless given here.
      if (umf->count("--u-max") == 0) umf_opt.u_max = sc.umf.u_max;
      if (umf->count("--u-min") == 0) umf_opt.u_min = sc.umf.u_min;
      if (umf->count("--points") == 0) umf_opt.points = sc.umf.points;
      if (umf->count("--relax") == 0) umf_opt.relax = sc.umf.relax;
      umf_opt.cache_dir = cache_dir(sc, cli_cache, no_cache);
      umf_opt.quiet = common.quiet;
      const auto r = gd::sim::umf_sweep(sc, umf_opt);
      gd::sim::write_umf_csv(output, r, prov);
      if (!umf_plot.empty()) gd::sim::plot_umf(umf_plot, r, prov.outputs.get());
      prov.outputs->commit();
      std::cout << "Umf " << r.umf << " m/s (bed weight " << r.weight << " Pa, plateau "
                << r.plateau << " Pa, " << r.particles << " particles)\n";
      return;
    }
    if (*peek) {
      check_h5_name(output);
      const auto so = gd::sim::RunStore::assemble_so_far(peek_run, output, prov, common.quiet);
      if (!common.quiet)
        std::cerr << "sim: " << output << ": " << so.snapshots << " snapshots to t = " << so.time
                  << " s of " << peek_run << "\n";
      return;
    }
    if (*prep) {
      check_h5_name(output);
      const auto sc = gd::sim::load_scenario(scenario_path, sets);
      const auto p =
          gd::sim::prepare_packing(sc, {cache_dir(sc, cli_cache, no_cache), common.quiet});
      prov.extra["scenario"] = sc.text;
      prov.extra["scenario_overrides"] = sc.overrides_text();
      gd::sim::write_packing(output, p, sc, prov);
      if (!common.quiet)
        std::cerr << "sim: " << output << ": " << p.particles.size() << " particles, surface at "
                  << p.surface << " m" << (p.from_cache ? " (from the cache)" : "") << "\n";
      return;
    }
    if (*swp) {
      exit_code = sweep_command(sweep_cli, threads, common.quiet, prov);
      return;
    }
    if (*presets) {
      list_presets(std::cout);
      return;
    }
    if (*rend) {
      gd::sim::render::finish_camera_options(cam_render);
      cam_render.clip.quiet = common.quiet;
      cam_render.clip.provenance = prov;
      const auto r = gd::sim::render::render_run(render_run_file, cam_render.clip);
      if (!common.quiet)
        std::cerr << "sim: " << cam_render.clip.output.string() << ": " << r.frames << " frames, "
                  << r.frames / std::max(1e-9, r.wall_seconds) << " frames/s\n";
      return;
    }
    mpi.emplace();
    gd::sim::RunOptions opt;
    opt.comm = mpi->communicator();
    // Only rank 0 reports: the others would repeat its lines.
    opt.quiet = common.quiet || !opt.comm.root();
    opt.provenance = prov;
    if (opt.comm.parallel() && !render_out.empty())
      throw gd::UsageError(
          "--render films on one rank only: run on " + std::to_string(opt.comm.size()) +
          " ranks without it, then film the run with `sim render RUN.h5 -o " + render_out + "`");
    gd::sim::RunReport rep;
    if (!resume.empty()) {
      if (!scenario_path.empty() || !sets.empty() || !output.empty())
        throw gd::UsageError(
            "--resume continues a run exactly as it was started: give no scenario, -o or --set");
      // A live render holds its frames until the run ends; the frames of the interrupted part
      // are gone with the process, so a resumed run is filmed from its file afterwards.
      if (!render_out.empty())
        throw gd::UsageError(
            "--resume does not film: once the run is complete, film it with "
            "`sim render " +
            resume + " -o " + render_out + "`");
      check_h5_name(resume);
      opt.output = resume;
      opt.until = until;
      for (const auto& [k, v] :
           gd::sim::umf_attributes_of_parts(gd::sim::RunStore::parts_dir(resume)))
        opt.provenance.extra[k] = v;
      // A complete run continued: its Umf record carries over from its run file.
      if (until > 0 && gd::sim::RunStore::extendable(resume)) {
        const gd::H5Reader h(resume);
        for (const char* k :
             {gd::sim::kUmfAttrValue, gd::sim::kUmfAttrSource, gd::sim::kUmfAttrRatio,
              gd::sim::kUmfAttrMeanEps, gd::sim::kUmfAttrKey})
          if (h.has_attribute("/", k)) opt.provenance.extra[k] = h.string_attribute("/", k);
      }
      rep = gd::sim::resume_run(opt);
    } else {
      if (until > 0) throw gd::UsageError("--until goes with --resume (use --set run.duration=T)");
      if (scenario_path.empty()) throw gd::UsageError("run: give a scenario file (or --resume)");
      if (output.empty()) throw gd::UsageError("run: give the output file with -o run.h5");
      check_h5_name(output);
      const auto sc0 = gd::sim::load_scenario(scenario_path, sets);
      if (!opt.quiet) warn_if_still(sc0);
      opt.output = output;
      opt.cache_dir = cache_dir(sc0, cli_cache, no_cache);
      // gas.Umf = "measure": refuse an unusable output before the sweep, not after it.
      if (sc0.umf.measure) gd::sim::RunStore::check_fresh(output);
      // Rank 0 alone measures Umf or reads it from the cache; the other ranks take its value bit
      // for bit (a sweep per rank would repeat the work and race on the cache entry).
      gd::sim::UmfRecord umf_rec;
      if (opt.comm.root()) umf_rec = gd::sim::resolve_umf(sc0, opt.cache_dir, opt.quiet);
      if (opt.comm.parallel()) {
        std::vector<double> v{umf_rec.umf, umf_rec.U_over_Umf, umf_rec.mean_eps};
        std::vector<char> src(umf_rec.source.begin(), umf_rec.source.end());
        opt.comm.broadcast(v);
        opt.comm.broadcast(src);
        umf_rec.umf = v.at(0);
        umf_rec.U_over_Umf = v.at(1);
        umf_rec.mean_eps = v.at(2);
        umf_rec.source.assign(src.begin(), src.end());
      }
      const auto sc = gd::sim::with_umf(sc0, umf_rec);
      for (const auto& [k, v] : gd::sim::umf_attributes(sc, umf_rec)) opt.provenance.extra[k] = v;
      std::unique_ptr<gd::sim::render::LiveRender> live;
      if (!render_out.empty()) {
        gd::sim::render::finish_camera_options(cam_run);
        cam_run.clip.output = render_out;
        cam_run.clip.quiet = true;
        cam_run.clip.provenance = prov;
        // The run file, its sidecar, the clip and the truth land together or not at all; the
        // clip's targets are checked now, before the packing and the stepping.
        opt.outputs = std::make_shared<gd::OutputSet>("sim");
        opt.outputs->add_input(scenario_path);
        opt.outputs->declare(output, gd::AtomicPath::Kind::File);
        opt.outputs->declare(render_out, gd::AtomicPath::Kind::File);
        if (!cam_run.clip.truth.empty())
          opt.outputs->declare(cam_run.clip.truth, gd::AtomicPath::Kind::File);
        cam_run.clip.provenance.outputs = opt.outputs;
        opt.on_step = [&](const gd::sim::Simulation& s) {
          if (!live) live = std::make_unique<gd::sim::render::LiveRender>(cam_run.clip, sc, s);
          live->observe(s);
        };
        opt.before_commit = [&] {
          if (live) live->finish();
        };
      } else if (!cam_run.clip.truth.empty()) {
        throw gd::UsageError("run: --truth goes with --render");
      }
      rep = gd::sim::run_scenario(sc, opt);
    }
    if (!rep.completed) {
      exit_code = 128 + rep.signal;
      if (!opt.comm.root()) return;
      std::cerr << "sim: stopped by signal " << rep.signal << " at step " << rep.step
                << " (t = " << rep.time
                << " s); checkpoint written. Continue with: sim run --resume "
                << opt.output.string() << "\n";
      if (!render_out.empty())
        std::cerr << "sim: the clip " << render_out
                  << " was not written; once the run is complete, film it with: sim render "
                  << opt.output.string() << " -o " << render_out << "\n";
      return;
    }
    if (!opt.quiet)
      std::cerr << "sim: " << opt.output.string() << ": " << rep.particles << " particles, "
                << rep.step << " steps (t = " << rep.time << " s), " << rep.snapshots
                << " snapshots, " << rep.particle_steps_per_s << " particle-steps/s"
                << (rep.packing_from_cache ? ", packing from the cache" : "")
                << (rep.gas_seconds > 0 ? ", gas " + std::to_string(rep.gas_seconds) + " s"
                                        : std::string())
                << (rep.ranks > 1
                        ? ", " + std::to_string(rep.ranks) + " ranks (" +
                              std::to_string(rep.columns) + " x " + std::to_string(rep.rows) +
                              " blocks, " + std::to_string(rep.ghosts) + " ghosts, " +
                              std::to_string(rep.migrations) + " migrations)"
                        : std::string())
                << "\n";
  });
  // An error on one rank: the others may wait for it in a collective.
  if (rc != 0 && mpi) mpi->abort(rc);
  return rc != 0 ? rc : exit_code;
}
