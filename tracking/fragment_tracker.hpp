#pragma once
// Follows the droplet and its fragments from frame to frame by the overlap of their
// components, and records split events as a tree of generations (docs/architecture.md, Tracker:
// "first split, second split, ..."). Only components that descend from the initial droplet
// belong to it, so a tracer cluster or a foreign blob elsewhere never becomes an edge.
//
// A fragment seen in several pieces is split only once the pieces have stayed apart for
// `persist` frames; the split is dated to the first of those frames. A connecting band that
// flickers at the segmentation's resolution therefore makes no spurious split. A split whose
// daughters join again into one within `rejoin` frames of it is undone: the band was still there
// (a sparse band, its droplet particles interleaved with bulk, shows and hides its last chain
// for longer than the persistence), and the fragment goes on as the parent; otherwise the
// parent's next parting counted as a second-generation split of a daughter that never split.
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/components.hpp"
#include "tracking/track_types.hpp"

namespace gd::tracking {

class FragmentTracker {
 public:
  FragmentTracker(int persist_frames, int rejoin_frames);

  // The droplet is component `droplet_label` of the first frame.
  void start(const Components& first, int droplet_label, long frame, double t_s);
  // Follows the fragments into this frame; returns the labels of the droplet's components.
  std::vector<int> update(const Components& current, long frame, double t_s);

  const std::vector<SplitEvent>& splits() const { return splits_; }
  std::vector<FragmentInfo> fragments() const;
  // Number of separate pieces of the droplet in the latest frame (before persistence).
  int pieces() const { return pieces_; }
  // The fragments alive in the latest frame: id and components (several while a split is
  // pending).
  struct Live {
    int id;
    std::vector<int> labels;
  };
  std::vector<Live> live() const;

 private:
  struct Tracked {
    FragmentInfo info;
    std::vector<int> labels;  // its components in the latest frame
    long pending_since = -1;  // first frame in which it was seen in pieces
    double pending_time = 0.0;
    int pending_frames = 0;
    bool alive = true;
  };
  void undo_rejoined_splits(long frame);
  int index_of(int id) const;  // into tracked_, -1: none
  int persist_, rejoin_;
  int next_id_ = 0;
  int pieces_ = 0;
  cv::Mat prev_labels_;
  std::vector<Tracked> tracked_;
  std::vector<SplitEvent> splits_;
};

}  // namespace gd::tracking
