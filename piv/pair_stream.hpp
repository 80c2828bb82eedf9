#pragma once
// Frame pairs from footage, streamed: only the frames the current pair needs are held, so
// memory stays flat however long the video is. Selection (docs/architecture.md, PIV: phase-locked
// sequences): take every `stride`-th frame from `first` on; pair each taken frame with the one
// `gap` taken frames later. The paper's 50 Hz footage shaken at 10 Hz: --stride 5 pairs frames
// 0–5, 5–10, ... (A and B at the same vibration phase, 0.1 s apart).
#include <deque>
#include <optional>

#include "core/frame_source.hpp"

namespace gd::piv {

struct PairSelection {
  long first = 0;       // first frame taken
  long stride = 1;      // take every n-th frame
  long gap = 1;         // B = the frame `gap` taken frames after A
  long max_pairs = -1;  // stop after this many pairs (-1: all)
  // Source frames between A and B.
  long separation() const { return gap * stride; }
};

struct FramePair {
  Frame a, b;
};

class PairStream {
 public:
  // Throws gd::Error when the selection is invalid (naming the option).
  PairStream(FrameSource& source, PairSelection selection);
  std::optional<FramePair> next();
  // Number of pairs the source will give, -1 when its length is unknown.
  long expected_pairs() const;

 private:
  FrameSource& src_;
  PairSelection sel_;
  std::deque<Frame> held_;
  long produced_ = 0;
};

}  // namespace gd::piv
