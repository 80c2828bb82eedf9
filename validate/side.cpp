#include "validate/side.hpp"

#include "core/error.hpp"
#include "core/footage_fingerprint.hpp"
#include "core/version.hpp"
#include "piv/piv_job.hpp"
#include "tracking/track_job.hpp"
#include "tracking/track_names.hpp"

namespace gd::validate {

namespace fs = std::filesystem;

namespace {

// A partial that core's writers leave while working on `out` (`out.partial-XXXXXX`), or empty.
std::string half_written(const fs::path& out) {
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  const std::string prefix = out.filename().string() + ".partial";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return e.path().string();
  return {};
}

bool is_track_folder(const fs::path& p) {
  return fs::is_directory(p) && fs::exists(p / tracking::names::kSummaryJson);
}

// Only inside the case folder: a field.h5 in a parent folder may be of any footage (one of an
// unrelated vortex pair once served both sides and every PIV metric "agreed").
fs::path piv_beside(const fs::path& dir) {
  for (const char* n : {"field.h5", "piv/field.h5"})
    if (fs::exists(dir / n)) return fs::weakly_canonical(dir / n);
  return {};
}

Provenance job_provenance(const std::string& tool, const std::string& side) {
  Provenance p;
  p.tool = tool;
  p.version = std::string(gd::version());
  p.command_line = "validate (" + side + " footage)";
  return p;
}

}  // namespace

Side load_side(const SideSpec& spec, const AnalysisSettings& settings, const fs::path& work_dir,
               bool quiet) {
  Side side;
  side.name = spec.name;
  if (spec.inputs.empty()) throw Error(spec.name, "no input given");
  for (std::size_t i = 0; i < spec.inputs.size(); ++i) {
    const fs::path in = spec.inputs[i];
    fs::path track_dir, piv_file;
    std::string footage;
    bool analysed = false;
    if (!fs::exists(in))
      if (const std::string half = half_written(in); !half.empty())
        throw Error(in.string(), "only a half-written output (" + half + ") is there");
    if (is_track_folder(in)) {
      track_dir = in;
      piv_file = piv_beside(in);
    } else if (is_track_folder(in / "track")) {
      // A case folder: its track/ and its field.h5 (or piv/field.h5).
      track_dir = in / "track";
      piv_file = piv_beside(in);
    } else if (fs::is_directory(in) &&
               (fs::exists(in / tracking::names::kEdgesCsv) ||
                fs::exists(in / tracking::names::kMasksH5) || fs::exists(in / "track"))) {
      throw Error(in.string(), "incomplete track output: no summary.json (a half-written output?)");
    } else {
      // Footage: analyse it here, with the side's calibration, else the footage's own sidecar
      // (sim render writes one; the side's frame rate still overrides it).
      std::optional<Calibration> cal = spec.calibration;
      std::error_code sec;
      if ((!cal || !cal->has_scale()) &&
          fs::is_regular_file(calibration_sidecar(in.string()), sec)) {
        Calibration c = Calibration::from_toml(calibration_sidecar(in.string()));
        if (cal && cal->has_fps()) c.fps = cal->fps;
        cal = c;
      }
      if (!cal || !cal->has_scale())
        throw Error(in.string(), spec.name +
                                     ".calibration: missing: footage needs its mm per px (give "
                                     "the side's calibration)");
      const fs::path rep_dir = work_dir / spec.name / ("rep" + std::to_string(i));
      fs::create_directories(rep_dir);
      tracking::TrackJob tj;
      tj.inputs = {in.string()};
      tj.output = (rep_dir / "track").string();
      tj.settings = settings.tracker;
      tj.calibration = *cal;
      tj.track.quiet = quiet;
      tj.log_name = "validate";
      const auto res = tracking::run_track_job(tj, job_provenance("track", spec.name));
      track_dir = tj.output;
      if (settings.run_piv) {
        piv::PivJob pj;
        pj.inputs = {in.string()};
        pj.settings = settings.piv;
        pj.selection.stride = settings.piv_stride;
        pj.average = settings.piv_average;
        pj.calibration = res.calibration;
        pj.outputs = {(rep_dir / "field.h5").string()};
        pj.quiet = quiet;
        piv::check_job(pj);
        piv::run_piv_job(pj, job_provenance("piv", spec.name));
        piv_file = rep_dir / "field.h5";
      }
      footage = in.string();
      analysed = true;
    }
    if (i < spec.piv_files.size() && !spec.piv_files[i].empty()) piv_file = spec.piv_files[i];
    auto track =
        std::make_shared<const tracking::TrackOutput>(tracking::read_track_output(track_dir));
    std::shared_ptr<const piv::FieldSeries> field;
    if (!piv_file.empty()) {
      field = std::make_shared<const piv::FieldSeries>(piv::read_field(piv_file));
      field->calibration.require_similarity(piv_file.string());
      if (!track->repetitions.empty())
        check_same_footage(piv_file.string(), field->footage, track_dir.string(),
                           track->repetitions.front().footage, quiet);
    }
    for (std::size_t r = 0; r < track->repetitions.size(); ++r) {
      Repetition rep;
      rep.track = track;
      rep.repetition = static_cast<int>(r);
      // One PIV file per input: it belongs to the input's first repetition.
      rep.piv = r == 0 ? field : nullptr;
      rep.piv_file = r == 0 ? piv_file : fs::path();
      rep.footage = analysed ? footage : track->repetitions[r].input;
      rep.analysed_here = analysed;
      side.reps.push_back(std::move(rep));
    }
  }
  for (std::size_t i = 0; i < side.reps.size(); ++i)
    side.reps[i].label = side.name + " " + std::to_string(i + 1);
  return side;
}

}  // namespace gd::validate
