#include "tracking/fragment_tracker.hpp"

#include <algorithm>
#include <map>

#include "core/error.hpp"

namespace gd::tracking {

FragmentTracker::FragmentTracker(int persist_frames, int rejoin_frames)
    : persist_(std::max(1, persist_frames)), rejoin_(std::max(0, rejoin_frames)) {}

int FragmentTracker::index_of(int id) const {
  for (std::size_t i = 0; i < tracked_.size(); ++i)
    if (tracked_[i].info.id == id) return static_cast<int>(i);
  return -1;
}

void FragmentTracker::undo_rejoined_splits(long frame) {
  for (auto ev = splits_.begin(); ev != splits_.end();) {
    bool undo = frame - ev->frame <= rejoin_;
    // Only a split whose daughters have not split themselves, all of them merged into one.
    for (const auto& other : splits_)
      undo = undo && std::find(ev->children.begin(), ev->children.end(), other.parent) ==
                         ev->children.end();
    int survivor = -1, alive = 0;
    for (int id : ev->children) {
      const int k = index_of(id);
      if (k < 0) {
        undo = false;
        continue;
      }
      if (tracked_[static_cast<std::size_t>(k)].alive) {
        ++alive;
        survivor = k;
      }
    }
    undo = undo && alive == 1;
    for (int id : ev->children) {
      const int k = index_of(id);
      if (!undo || k == survivor) continue;
      undo = tracked_[static_cast<std::size_t>(k)].info.merged_into ==
             tracked_[static_cast<std::size_t>(survivor)].info.id;
    }
    const int pk = index_of(ev->parent);
    if (!undo || pk < 0) {
      ++ev;
      continue;
    }
    Tracked& parent = tracked_[static_cast<std::size_t>(pk)];
    const Tracked& s = tracked_[static_cast<std::size_t>(survivor)];
    parent.alive = true;
    parent.labels = s.labels;
    parent.info.last_frame = frame;
    parent.pending_since = s.pending_since;
    parent.pending_time = s.pending_time;
    parent.pending_frames = s.pending_frames;
    const std::vector<int> children = ev->children;
    tracked_.erase(std::remove_if(tracked_.begin(), tracked_.end(),
                                  [&](const Tracked& t) {
                                    return std::find(children.begin(), children.end(), t.info.id) !=
                                           children.end();
                                  }),
                   tracked_.end());
    ev = splits_.erase(ev);
  }
}

void FragmentTracker::start(const Components& first, int droplet_label, long frame, double) {
  if (droplet_label < 1 || droplet_label > static_cast<int>(first.list.size()))
    throw Error("fragments", "no droplet component to start from");
  tracked_.clear();
  splits_.clear();
  Tracked t;
  t.info = {next_id_++, -1, 0, frame, frame, -1};
  t.labels = {droplet_label};
  tracked_.push_back(t);
  first.labels.copyTo(prev_labels_);
  pieces_ = 1;
}

std::vector<int> FragmentTracker::update(const Components& cur, long frame, double t_s) {
  if (prev_labels_.empty()) throw Error("fragments", "update() before start()");
  // Which fragment owned each previous label.
  std::map<int, int> owner_of_prev;  // prev label -> index into tracked_
  for (std::size_t i = 0; i < tracked_.size(); ++i)
    if (tracked_[i].alive)
      for (int l : tracked_[i].labels) owner_of_prev[l] = static_cast<int>(i);
  // Overlap of each current component with each previous droplet component.
  std::map<std::pair<int, int>, long> overlap;  // (current, prev) -> pixels
  for (int y = 0; y < cur.labels.rows; ++y) {
    const int* c = cur.labels.ptr<int>(y);
    const int* p = prev_labels_.ptr<int>(y);
    for (int x = 0; x < cur.labels.cols; ++x)
      if (c[x] > 0 && p[x] > 0 && owner_of_prev.count(p[x])) ++overlap[{c[x], p[x]}];
  }
  // Each current component goes to the fragment it overlaps most.
  std::map<int, std::map<int, long>> by_current;  // current -> fragment -> pixels
  for (const auto& [key, n] : overlap) by_current[key.first][owner_of_prev[key.second]] += n;
  std::vector<std::vector<int>> new_labels(tracked_.size());
  std::vector<int> merged_into(tracked_.size(), -1);
  for (const auto& [label, frags] : by_current) {
    const auto best = std::max_element(frags.begin(), frags.end(), [](auto& a, auto& b) {
      return a.second != b.second ? a.second < b.second : a.first > b.first;
    });
    new_labels[static_cast<std::size_t>(best->first)].push_back(label);
    for (const auto& [f, n] : frags)
      if (f != best->first) merged_into[static_cast<std::size_t>(f)] = best->first;
  }
  std::vector<Tracked> born;
  for (std::size_t i = 0; i < tracked_.size(); ++i) {
    Tracked& t = tracked_[i];
    if (!t.alive) continue;
    t.labels = new_labels[i];
    if (t.labels.empty()) {  // vanished, or swallowed by another fragment
      t.alive = false;
      if (merged_into[i] >= 0)
        t.info.merged_into = tracked_[static_cast<std::size_t>(merged_into[i])].info.id;
      continue;
    }
    t.info.last_frame = frame;
    if (t.labels.size() < 2) {
      t.pending_since = -1;
      t.pending_frames = 0;
      continue;
    }
    if (t.pending_since < 0) {
      t.pending_since = frame;
      t.pending_time = t_s;
    }
    if (++t.pending_frames < persist_) continue;
    // The pieces have stayed apart long enough: a split, dated to their first frame apart.
    SplitEvent ev;
    ev.frame = t.pending_since;
    ev.time_s = t.pending_time;
    ev.parent = t.info.id;
    ev.generation = t.info.generation + 1;
    std::sort(t.labels.begin(), t.labels.end(), [&](int a, int b) {
      return cur.list[static_cast<std::size_t>(a - 1)].centroid.x <
             cur.list[static_cast<std::size_t>(b - 1)].centroid.x;
    });
    for (int l : t.labels) {
      Tracked child;
      child.info = {next_id_++, t.info.id, ev.generation, t.pending_since, frame, -1};
      child.labels = {l};
      ev.children.push_back(child.info.id);
      born.push_back(child);
    }
    splits_.push_back(ev);
    t.alive = false;
    t.info.last_frame = t.pending_since - 1;
  }
  for (auto& b : born) tracked_.push_back(b);
  undo_rejoined_splits(frame);
  std::vector<int> labels;
  for (const auto& t : tracked_)
    if (t.alive) labels.insert(labels.end(), t.labels.begin(), t.labels.end());
  std::sort(labels.begin(), labels.end());
  pieces_ = static_cast<int>(labels.size());
  cur.labels.copyTo(prev_labels_);
  return labels;
}

std::vector<FragmentTracker::Live> FragmentTracker::live() const {
  std::vector<Live> out;
  for (const auto& t : tracked_)
    if (t.alive) out.push_back({t.info.id, t.labels});
  return out;
}

std::vector<FragmentInfo> FragmentTracker::fragments() const {
  std::vector<FragmentInfo> out;
  for (const auto& t : tracked_) out.push_back(t.info);
  return out;
}

}  // namespace gd::tracking
