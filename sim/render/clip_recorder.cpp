#include "sim/render/clip_recorder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/core.hpp>

#include "core/calibration.hpp"
#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/output_set.hpp"
#include "core/progress.hpp"
#include "sim/render/run_timeline.hpp"

namespace gd::sim::render {

namespace {

CameraSettings with_defaults(CameraSettings c, const Scenario& sc) {
  if (c.tracer_seed == 0) c.tracer_seed = sc.seed;
  return c;
}

}  // namespace

ClipRecorder::ClipRecorder(const ClipOptions& o, const Scenario& sc, std::vector<double> radius,
                           const std::vector<std::int32_t>& type, double t_first, double t_last)
    : o_(o),
      cam_(with_defaults(o.camera, sc)),
      vib_(sc.vibration),
      renderer_(cam_, sc.box, std::move(radius),
                assign_kinds(type, sc.droplet.type, cam_.tracer_fraction, cam_.tracer_seed)) {
  const double e = cam_.exposure_s;
  t_start_ = cam_.t_start >= 0 ? cam_.t_start : t_first + e / 2;
  t_last_ = cam_.t_end >= 0 ? std::min(cam_.t_end, t_last) : t_last;
  if (t_start_ - e / 2 < t_first - 1e-12)
    throw Error("--start", "the first exposure begins before the first snapshot");
  // Frames whose exposure ends by t_last.
  const double span = t_last_ - e / 2 - t_start_;
  max_frames_ = span < -1e-12 ? 0 : static_cast<long>(std::floor(span * cam_.fps + 1e-9)) + 1;
  if (cam_.max_frames >= 0) max_frames_ = std::min<long>(max_frames_, cam_.max_frames);
  if (max_frames_ <= 0)
    throw Error(o.output.string(), "the run is too short for a single frame at this exposure");
  FrameSinkOptions so;
  so.fps = cam_.fps;
  so.codec = o.codec;
  Provenance prov = o.provenance;
  prov.calibration.mm_per_px = cam_.mm_per_px;
  if (!prov.outputs) {
    own_outputs_ = std::make_shared<OutputSet>(prov.tool.empty() ? "sim" : prov.tool);
    prov.outputs = own_outputs_;
  }
  so.outputs = prov.outputs.get();
  sink_ = create_frame_sink(o.output, so);
  if (!o.truth.empty()) {
    builder_ = std::make_unique<TruthBuilder>(renderer_, o.truth_settings);
    prov.extra["scenario"] = sc.text;
    truth_ = std::make_unique<TruthWriter>(o.truth, prov, builder_->grid(), o.truth_settings,
                                           renderer_.kinds());
  }
  step_ = 0;
  plan_.clear();
}

ClipRecorder::~ClipRecorder() = default;

bool ClipRecorder::done() const {
  return frame_ >= max_frames_;
}

void ClipRecorder::plan(double max_speed) {
  if (!needs_plan()) throw Error("clip", "frame already planned");
  const double e = cam_.exposure_s, t = frame_time(frame_);
  int s = cam_.substeps;
  if (s <= 0) {
    const double vib = vib_.amplitude * 2 * M_PI * vib_.frequency;
    const double blur_px = (max_speed + vib) * e * renderer_.view().px_per_m();
    s = std::clamp(static_cast<int>(std::ceil(blur_px / cam_.max_substep_px - 1e-9)), 1, 64);
  }
  substeps_ = s;
  plan_.clear();
  for (int k = 0; k < s; ++k) plan_.push_back({t + e * ((k + 0.5) / s - 0.5), k});
  if (truth_) plan_.push_back({t, -1});
  std::stable_sort(plan_.begin(), plan_.end(),
                   [](const Sample& a, const Sample& b) { return a.t < b.t; });
  step_ = 0;
  next_ = plan_[0].t;
  acc_.create(renderer_.view().size(), CV_32F);
  if (s > 1) acc_.setTo(cv::Scalar(0));
}

void ClipRecorder::supply(std::span<const double> xyz) {
  if (done() || plan_.empty()) throw Error("clip", "no sample wanted now");
  const Sample& s = plan_[step_];
  const double delta = vib_.displacement(s.t);
  if (s.role >= 0) {
    if (substeps_ == 1) {
      renderer_.draw(acc_, xyz, delta);
    } else {
      renderer_.draw(img_, xyz, delta);
      acc_ += img_;
    }
  } else {
    // Truth at the frame time; the previous frame's truth needed these positions.
    now_xyz_.assign(xyz.begin(), xyz.end());
    now_delta_ = delta;
    if (pending_) {
      truth_->write(builder_->build(frame_ - 1, pending_t_, pending_delta_, pending_ids_,
                                    pending_xyz_, now_xyz_, now_delta_));
      pending_ = false;
    }
    renderer_.ids(ids_, xyz, delta);
    ids_.copyTo(pending_ids_);
    pending_xyz_ = now_xyz_;
    pending_t_ = s.t;
    pending_delta_ = delta;
    pending_ = true;
  }
  if (++step_ < plan_.size()) {
    next_ = plan_[step_].t;
    return;
  }
  end_frame();
}

void ClipRecorder::end_frame() {
  if (substeps_ > 1) acc_ *= 1.0 / substeps_;
  SensorModel sensor = cam_.sensor;
  expose(acc_, sensor, static_cast<std::uint64_t>(frame_), out_);
  sink_->write(out_);
  ++frame_;
  plan_.clear();
  next_ = std::numeric_limits<double>::infinity();
}

void ClipRecorder::finish() {
  if (frame_ == 0) throw Error(o_.output.string(), "no frame was rendered");
  if (truth_) {
    if (pending_)
      truth_->write(builder_->build(frame_ - 1, pending_t_, pending_delta_, pending_ids_,
                                    pending_xyz_, {}, 0.0));
    truth_->commit();
  }
  sink_->commit();
  // The clip's calibration beside it, so that no tool needs --scale or --fps retyped for it.
  Calibration cal;
  cal.mm_per_px = cam_.mm_per_px;
  cal.fps = cam_.fps;
  write_calibration_sidecar(calibration_sidecar(o_.output.string()), cal,
                            own_outputs_ ? own_outputs_.get() : o_.provenance.outputs.get());
  if (own_outputs_) own_outputs_->commit();
}

RenderReport render_run(const std::filesystem::path& run_file, const ClipOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunReader run(run_file);
  const Scenario sc =
      parse_scenario(run.scenario(), run_file.string() + " (scenario)", run.scenario_overrides());
  RunTimeline tl(run);
  // The clip and truth together or neither, and neither may be the run file it films.
  ClipOptions oo = o;
  std::shared_ptr<OutputSet> outputs = o.provenance.outputs;
  if (!outputs) {
    outputs = std::make_shared<OutputSet>(o.provenance.tool.empty() ? "sim" : o.provenance.tool);
    oo.provenance.outputs = outputs;
  }
  outputs->add_input(run_file);
  ClipRecorder rec(oo, sc, run.radius(), run.type(), tl.t_first(), tl.t_last());
  Progress progress("sim render", rec.total_frames(), o.quiet);
  std::vector<double> xyz;
  long shown = 0;
  const double zmax_truth = std::numeric_limits<double>::infinity();
  while (!rec.done()) {
    if (rec.needs_plan()) rec.plan(tl.max_speed(rec.frame_time(rec.frames())));
    const double t = rec.next_time();
    // Truth needs every bead's next position (a bead may leave the layer); drawing only the
    // layer's.
    tl.positions(t, o.truth.empty() ? rec.layer_depth() : zmax_truth, xyz);
    rec.supply(xyz);
    if (rec.frames() > shown) {
      progress.advance(rec.frames() - shown);
      shown = rec.frames();
    }
  }
  rec.finish();
  if (!o.provenance.outputs) outputs->commit();
  progress.finish();
  RenderReport rep;
  rep.frames = rec.frames();
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace gd::sim::render
