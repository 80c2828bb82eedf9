#pragma once
// A clip being recorded: frame k is exposed over [t_k − e/2, t_k + e/2] (t_k = t_start + k/fps,
// exposure e), integrated over sub-steps at which the caller supplies the bead positions; the
// frames go out through core's sinks (AVI/FFV1, MP4, PNG folder, TIFF stack by the name) and,
// optionally, the ground truth beside them. The caller is either a run file (render_run, which
// interpolates between snapshots) or a running simulation (`sim run --render`), which supplies
// the positions of the time step nearest each sample time.
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "core/frame_sink.hpp"
#include "core/provenance.hpp"
#include "sim/dem/vibration.hpp"
#include "sim/render/ground_truth.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim::render {

struct ClipOptions {
  std::filesystem::path output;  // clip (.avi, .mp4, .tif, folder)
  std::filesystem::path truth;   // truth.h5 ("" = none)
  CameraSettings camera;
  TruthSettings truth_settings = TruthSettings::from_tools();
  std::string codec;  // FrameSinkOptions::codec
  bool quiet = false;
  // provenance.outputs: the set the clip and truth join (committed by its owner); when null the
  // recorder makes its own and commits both together in finish(), or neither.
  Provenance provenance;
};

class ClipRecorder {
 public:
  // radius [m] and type by particle id; t_first, t_last: the span positions exist for.
  ClipRecorder(const ClipOptions& o, const Scenario& sc, std::vector<double> radius,
               const std::vector<std::int32_t>& type, double t_first, double t_last);
  ~ClipRecorder();
  bool done() const;
  // Before each frame: plan its sample instants; max_speed, the fastest bead [m/s] around the
  // frame, sets the blur sub-steps.
  bool needs_plan() const { return plan_.empty() && !done(); }
  void plan(double max_speed);
  // The next instant positions are wanted for (after plan; infinity when complete).
  double next_time() const { return done() ? std::numeric_limits<double>::infinity() : next_; }
  // Positions (3N, id order, container frame; NaN for beads that are not in the camera layer)
  // at next_time().
  void supply(std::span<const double> xyz);
  long total_frames() const { return max_frames_; }
  // Writes the last truth frame and commits the clip and truth, both or neither (into the
  // caller's output set when it gave one). Throws when no frame was made.
  void finish();
  long frames() const { return frame_; }
  const FrameRenderer& renderer() const { return renderer_; }
  double frame_time(long k) const { return t_start_ + static_cast<double>(k) / cam_.fps; }
  double layer_depth() const { return renderer_.layer_depth(); }

 private:
  struct Sample {
    double t;
    int role;  // ≥ 0: blur sub-step; −1: the frame time (truth)
  };
  void end_frame();
  ClipOptions o_;
  std::shared_ptr<OutputSet> own_outputs_;  // when the caller gave none
  CameraSettings cam_;
  Vibration vib_;
  FrameRenderer renderer_;
  std::unique_ptr<TruthBuilder> builder_;
  std::unique_ptr<TruthWriter> truth_;
  std::unique_ptr<FrameSink> sink_;
  double t_start_ = 0, t_last_ = 0;
  long frame_ = 0, max_frames_ = 0;
  std::vector<Sample> plan_;
  std::size_t step_ = 0;
  double next_ = 0;
  int substeps_ = 1;
  cv::Mat acc_, img_, ids_, out_;
  // Truth of the previous frame, waiting for the positions at this frame.
  bool pending_ = false;
  cv::Mat pending_ids_;
  std::vector<double> pending_xyz_;
  double pending_t_ = 0, pending_delta_ = 0;
  std::vector<double> now_xyz_;
  double now_delta_ = 0;
  bool have_now_ = false;
};

// `sim render`: a run file to a clip (and its truth).
struct RenderReport {
  long frames = 0;
  double wall_seconds = 0;
};
RenderReport render_run(const std::filesystem::path& run_file, const ClipOptions& o);

}  // namespace gd::sim::render
