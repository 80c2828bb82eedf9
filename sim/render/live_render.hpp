#pragma once
// `sim run --render clip.avi`: the camera watching a running simulation, so no snapshot file is
// needed. Each sample instant takes the positions of the first time step at or after it (the
// DEM step, 1e-5 s by default, is far below any exposure sub-step).
#include "sim/coupled/simulation.hpp"
#include "sim/render/clip_recorder.hpp"

namespace gd::sim::render {

class LiveRender {
 public:
  LiveRender(const ClipOptions& o, const Scenario& sc, const Simulation& sim);
  // After every step (and after setup).
  void observe(const Simulation& sim);
  // Commits the clip; false when the run ended before a single frame was complete.
  void finish();
  long frames() const { return rec_->frames(); }

 private:
  std::unique_ptr<ClipRecorder> rec_;
  std::vector<double> xyz_;
  double half_dt_ = 0;
};

}  // namespace gd::sim::render
