#include "validate/validate_job.hpp"

#include "core/atomic_path.hpp"
#include "core/error.hpp"
#include "validate/null_spread.hpp"
#include "validate/report.hpp"

namespace gd::validate {

namespace fs = std::filesystem;

ValidateResult run_validate_job(const ValidateJob& job, const Provenance& prov) {
  if (job.output.empty()) throw Error("output", "no report folder given");
  if (job.simulation.inputs.empty()) throw Error("simulation", "no input given");
  const bool compare = !job.experiment.inputs.empty();
  if (!compare && job.paper_preset.empty())
    throw Error("experiment", "no input given (or check one case against the paper)");
  // Checked before any work.
  const std::string preset = job.paper_preset.empty() ? "" : canonical_preset(job.paper_preset);
  // A complete report replaces an earlier report of the same name, never anything else.
  const fs::path final_dir = fs::path(job.output).filename().empty()
                                 ? fs::path(job.output).parent_path()
                                 : fs::path(job.output);
  if (fs::exists(final_dir) &&
      !(fs::is_directory(final_dir) && fs::exists(final_dir / "metrics.json")))
    throw Error(final_dir.string(), "exists and is not a validate report: not replacing it");
  AtomicPath out(job.output, AtomicPath::Kind::Directory);
  const fs::path dir = out.partial();
  const Side sim = load_side(job.simulation, job.analysis, dir / "analysis", job.quiet);
  Side exp;
  if (compare) exp = load_side(job.experiment, job.analysis, dir / "analysis", job.quiet);

  ValidateResult res;
  ReportInput in;
  in.simulation = &sim;
  in.tolerances = job.tolerances;
  in.align = job.align;
  in.provenance = prov;
  in.partial = dir;
  in.final = out.final_path();
  Comparison cmp;
  SideCurves curves;
  if (compare) {
    cmp = compare_sides(sim, exp, job.align, job.tolerances);
    // Verdicts against the spread of repetitions of one scenario, not one fit's standard error.
    cmp.null = null_from_repetitions(sim, exp, job.align, job.tolerances);
    judge_against_null(cmp.metrics, cmp.null, job.tolerances, static_cast<int>(sim.reps.size()),
                       static_cast<int>(exp.reps.size()));
    in.experiment = &exp;
    in.comparison = &cmp;
    res.metrics = cmp.metrics;
  }
  if (!preset.empty()) {
    curves = compare ? cmp.sim : side_curves(sim, job.align);
    res.facts = check_paper_facts(preset, sim, curves, job.tolerances);
    in.paper_preset = preset;
    in.facts = res.facts;
    in.paper_curves = &curves;
  }
  res.document = write_report(dir, in);
  out.commit();
  return res;
}

}  // namespace gd::validate
