#include "tests/validate/case_factory.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/csv_reader.hpp"
#include "core/csv_writer.hpp"
#include "core/json_writer.hpp"
#include "piv/field_output.hpp"
#include "piv/field_reader.hpp"
#include "piv/piv_job.hpp"
#include "tracking/track_job.hpp"
#include "tracking/track_names.hpp"
#include "tracking/track_outputs.hpp"
#include "tracking/track_reader.hpp"

namespace gd::validate::test {

namespace fs = std::filesystem;
namespace names = tracking::names;
using nlohmann::json;

namespace {

Provenance prov(const std::string& tool) {
  Provenance p;
  p.tool = tool;
  p.version = "test";
  p.command_line = tool + " (validate test)";
  return p;
}

// Rewrites edges.csv through a per-row function of the columns.
void rewrite_edges(
    const fs::path& track_dir, const Calibration& cal,
    const std::function<void(const CsvTable&, std::size_t, std::vector<double>&)>& f) {
  const CsvTable t = CsvTable::read(track_dir / names::kEdgesCsv);
  Provenance p = prov("track");
  p.calibration = cal;
  {
    CsvWriter w(track_dir / "edges.new.csv", p, t.columns());
    for (std::size_t r = 0; r < t.rows(); ++r) {
      std::vector<double> row;
      for (const auto& c : t.columns()) row.push_back(t.column(c)[r]);
      f(t, r, row);
      w.row(row);
    }
    w.commit();
  }
  fs::rename(track_dir / "edges.new.csv", track_dir / names::kEdgesCsv);
}

int col(const CsvTable& t, const std::string& name) {
  for (std::size_t i = 0; i < t.columns().size(); ++i)
    if (t.columns()[i] == name) return static_cast<int>(i);
  return -1;
}

Calibration calibration_of(const fs::path& track_dir) {
  return tracking::read_track_output(track_dir).calibration;
}

}  // namespace

void make_case(const fs::path& dir, const samples::DropletClipParams& p, bool with_piv) {
  fs::create_directories(dir);
  const std::string clip = (dir / "clip.avi").string();
  samples::write_clip(samples::SyntheticDropletClip(p), clip);
  tracking::TrackJob tj;
  tj.inputs = {clip};
  tj.output = (dir / "track").string();
  tj.calibration.mm_per_px = p.mm_per_px;
  tj.track.quiet = true;
  const auto res = tracking::run_track_job(tj, prov("track"));
  if (!with_piv) return;
  piv::PivJob pj;
  pj.inputs = {clip};
  pj.selection.stride = 5;
  pj.average = 3;
  pj.calibration = res.calibration;
  pj.outputs = {(dir / "field.h5").string()};
  pj.quiet = true;
  piv::run_piv_job(pj, prov("piv"));
}

void copy_case(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

void shift_edges(const fs::path& track_dir, double dx_mm, double dy_mm) {
  const Calibration cal = calibration_of(track_dir);
  const double kx = dx_mm / cal.mm_per_px, ky = dy_mm / cal.mm_per_px;
  rewrite_edges(track_dir, cal, [&](const CsvTable& t, std::size_t, std::vector<double>& row) {
    for (const char* c : {"left_x_px", "right_x_px"}) row[col(t, c)] += kx;
    for (const char* c : {"left_y_px", "right_y_px"}) row[col(t, c)] += ky;
    for (const char* c : {"left_x_mm", "right_x_mm"}) row[col(t, c)] += dx_mm;
    for (const char* c : {"left_y_mm", "right_y_mm"}) row[col(t, c)] += dy_mm;
  });
}

void edit_summary(const fs::path& track_dir, const std::function<void(json&)>& edit) {
  json j = read_json(track_dir / names::kSummaryJson);
  edit(j);
  Provenance p = prov("track");
  j.erase("provenance");
  write_json(track_dir / "summary.new.json", j, p);
  fs::rename(track_dir / "summary.new.json", track_dir / names::kSummaryJson);
}

void retime(const fs::path& case_dir, double factor) {
  const fs::path td = case_dir / "track";
  Calibration cal = calibration_of(td);
  cal.fps /= factor;
  rewrite_edges(td, cal, [&](const CsvTable& t, std::size_t, std::vector<double>& row) {
    row[col(t, "t_s")] *= factor;
  });
  edit_summary(td, [&](json& j) {
    j["calibration"]["fps"] = cal.fps;
    for (auto& s : j["splits"]) s["time_s"] = s["time_s"].get<double>() * factor;
    for (auto& r : j["repetitions"])
      for (auto& s : r["splits"]) s["time_s"] = s["time_s"].get<double>() * factor;
    // Velocities are per second: they slow down by the factor.
    for (const char* k : {"v_vert_mm_s", "v_hor_mm_s"})
      if (j[k].is_number()) j[k] = j[k].get<double>() / factor;
  });
  if (fs::exists(case_dir / "field.h5")) fs::remove(case_dir / "field.h5");
}

void offset_time(const fs::path& td, double seconds) {
  const Calibration cal = calibration_of(td);
  rewrite_edges(td, cal, [&](const CsvTable& t, std::size_t, std::vector<double>& row) {
    row[col(t, "t_s")] += seconds;
  });
  edit_summary(td, [&](json& j) {
    for (auto& s : j["splits"]) s["time_s"] = s["time_s"].get<double>() + seconds;
    for (auto& r : j["repetitions"])
      for (auto& s : r["splits"]) s["time_s"] = s["time_s"].get<double>() + seconds;
  });
}

void rescale(const fs::path& case_dir, int factor) {
  const fs::path td = case_dir / "track";
  const tracking::TrackOutput before = tracking::read_track_output(td);
  Calibration cal = before.calibration;
  const double f = factor, off = (factor - 1) / 2.0;
  auto px = [&](double v) { return f * v + off; };
  cal.mm_per_px /= f;
  cal.origin_px = {px(cal.origin_px.x), px(cal.origin_px.y)};
  rewrite_edges(td, cal, [&](const CsvTable& t, std::size_t, std::vector<double>& row) {
    for (const char* c : {"left_x_px", "left_y_px", "right_x_px", "right_y_px"})
      row[col(t, c)] = px(row[col(t, c)]);
  });
  edit_summary(td, [&](json& j) {
    j["calibration"] = cal.to_json();
    for (auto& r : j["repetitions"]) {
      for (const char* k :
           {"origin_px", "initial_left_edge_px", "initial_right_edge_px", "initial_centroid_px"})
        r[k] = {px(r[k][0].get<double>()), px(r[k][1].get<double>())};
      r["width_px"] = r["width_px"].get<int>() * factor;
      r["height_px"] = r["height_px"].get<int>() * factor;
    }
  });
  {  // masks.h5: each stored mask pixel becomes factor × factor pixels.
    std::vector<tracking::MaskFrames> repetitions;
    for (std::size_t r = 0; r < before.repetitions.size(); ++r)
      repetitions.push_back(tracking::read_masks(td / names::kMasksH5, static_cast<int>(r)));
    {
      tracking::MaskWriter w(td / "masks.new.h5", prov("track"), repetitions[0].subsample,
                             repetitions[0].stride);
      for (std::size_t r = 0; r < repetitions.size(); ++r) {
        const int s = repetitions[r].subsample;
        w.begin_repetition(static_cast<int>(r), {before.repetitions[r].frame_size.width * factor,
                                                 before.repetitions[r].frame_size.height * factor});
        for (std::size_t k = 0; k < repetitions[r].masks.size(); ++k) {
          cv::Mat full;
          cv::resize(repetitions[r].masks[k], full, {}, s * f, s * f, cv::INTER_NEAREST);
          w.add(repetitions[r].frame[k], full);
        }
      }
      w.commit();
    }
    fs::rename(td / "masks.new.h5", td / names::kMasksH5);
  }
  if (fs::exists(case_dir / "field.h5")) {
    const auto s = piv::read_field_h5(case_dir / "field.h5");
    std::vector<piv::VectorField> fields = s.fields;
    for (auto& v : fields) {
      for (auto& x : v.x) x = px(x);
      for (auto& y : v.y) y = px(y);
      for (auto& u : v.u) u *= f;
      for (auto& w : v.v) w *= f;
      v.calibration = cal;
    }
    Provenance p = prov("piv");
    p.calibration = cal;
    {
      piv::FieldH5Output out(case_dir / "field.new.h5", p, fields[0], s.settings);
      for (const auto& v : fields) out.append(v);
      out.commit();
    }
    fs::rename(case_dir / "field.new.h5", case_dir / "field.h5");
  }
}

}  // namespace gd::validate::test
