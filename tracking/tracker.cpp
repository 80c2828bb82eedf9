#include "tracking/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/leading_edges.hpp"
#include "core/progress.hpp"
#include "tracking/droplet_bodies.hpp"
#include "tracking/edge_velocity.hpp"
#include "tracking/exp_fit.hpp"
#include "tracking/fragment_tracker.hpp"
#include "tracking/overlay.hpp"
#include "tracking/segmentation.hpp"
#include "tracking/splitting_angle.hpp"

namespace gd::tracking {

const char* to_string(EdgeFlag f) {
  switch (f) {
    case EdgeFlag::Ok:
      return "ok";
    case EdgeFlag::NoDroplet:
      return "no droplet";
    case EdgeFlag::Jump:
      return "jump";
    case EdgeFlag::Border:
      return "border";
  }
  return "?";
}

namespace {

std::string mm2(double px_area, double mm_per_px) {
  std::ostringstream s;
  s.precision(3);
  s << px_area * mm_per_px * mm_per_px << " mm^2";
  return s.str();
}

// The droplet to track among the first frame's bodies (TrackerSettings::first_droplet).
const Component* first_droplet(const Components& c, int choice, const std::string& input,
                               long frame) {
  std::vector<const Component*> all;
  for (const auto& k : c.list)
    if (k.area_px > 0) all.push_back(&k);
  std::sort(all.begin(), all.end(),
            [](const Component* a, const Component* b) { return a->centroid.x < b->centroid.x; });
  if (all.empty()) return nullptr;
  if (choice == -1) return c.largest();
  if (choice == 0 && all.size() == 1) return all.front();
  std::ostringstream where;
  where.precision(0);
  where << std::fixed;
  for (std::size_t i = 0; i < all.size(); ++i)
    where << (i ? ", " : "") << i + 1 << ": (" << all[i]->centroid.x << ", " << all[i]->centroid.y
          << ") px";
  if (choice == 0)
    throw Error::at_frame(input, frame,
                          std::to_string(all.size()) +
                              " droplets in the first frame, not joined by a band one "
                              "droplet-particle diameter wide (centroids, left to right: " +
                              where.str() + "); track one with --droplet 1.." +
                              std::to_string(all.size()) + " or --droplet largest");
  if (choice > static_cast<int>(all.size()))
    throw Error::at_frame(input, frame,
                          "--droplet " + std::to_string(choice) + ": the first frame holds " +
                              std::to_string(all.size()) + " droplet(s) (" + where.str() + ")");
  return all[static_cast<std::size_t>(choice - 1)];
}

}  // namespace

Tracker::Tracker(TrackerSettings settings, Calibration calibration, cv::Mat roi, cv::Mat background)
    : s_(std::move(settings)),
      cal_(calibration),
      roi_(std::move(roi)),
      background_(std::move(background)) {
  s_.validate();
  if (!cal_.has_scale()) throw Error("calibration", "the tracker needs --scale (mm per px)");
}

RepetitionResult Tracker::track(FrameSource& src, const TrackSinks& sinks,
                                const TrackOptions& opt) const {
  RepetitionResult res;
  res.input = src.name();
  const long available = src.size() < 0 ? -1
                         : opt.last_frame >= 0
                             ? std::min(src.size(), opt.last_frame + 1) - opt.first_frame
                             : src.size() - opt.first_frame;
  if (available >= 0 && available < s_.fit.min_points)
    throw Error(src.name(), "the clip has " + std::to_string(std::max(0L, available)) +
                                " frames to track; the alpha(y_h) fit needs at least " +
                                std::to_string(s_.fit.min_points) + " (--fit-min-points)");
  DropletSegmenter seg(s_, cal_.mm_per_px, roi_, background_);
  FragmentTracker fragments(s_.split_persist_frames, s_.split_rejoin_frames);
  Progress progress("track " + src.name(), available, opt.quiet);
  const double jump_px = seg.px().max_jump_px;
  const BodyParams body_params{seg.px().droplet_px, s_.band.join_diameters,
                               s_.band.lobe_min_diameters, s_.band.lobe_persistence_diameters,
                               s_.band.close_sparse_texture};
  const double criterion_px = s_.band.criterion_diameters * seg.px().droplet_px;
  std::map<int, std::pair<long, double>> band_below;  // fragment id -> first frame, time
  res.droplet_px = seg.px().droplet_px;
  EdgePoint last_left, last_right;
  long last_frame = 0;
  bool started = false;
  while (auto f = src.next()) {
    if (f->index < opt.first_frame) continue;
    if (opt.last_frame >= 0 && f->index > opt.last_frame) break;
    FrameRecord rec;
    rec.frame = f->index;
    rec.t_s = cal_.has_fps() ? cal_.time_s(f->index) : f->time_s;
    const Segmentation sg = seg.segment(f->image);
    const Bodies bodies = find_bodies(sg.white, sg.components, body_params, seg.border());
    const Components& comps = bodies.components;
    std::vector<int> family;
    if (!started) {
      res.frame_size = f->image.size();
      res.white_threshold = seg.white_threshold();
      res.fraction_threshold = seg.fraction_threshold();
      res.dark_level = seg.dark_level();
      const Component* drop = first_droplet(comps, s_.first_droplet, src.name(), f->index);
      if (!drop)
        throw Error::at_frame(src.name(), f->index,
                              "no droplet found: no white region reaches the minimum area of " +
                                  mm2(seg.px().min_area_px, cal_.mm_per_px) +
                                  " (check --scale, --white-threshold, --fraction-threshold, "
                                  "--min-area, --lighting)");
      if (drop->touches_border)
        throw Error::at_frame(src.name(), f->index,
                              "the droplet touches the image border (or the ROI edge): its "
                              "leading edges would be cut off; start with the droplet inside "
                              "the view");
      fragments.start(comps, drop->label, f->index, rec.t_s);
      family = {drop->label};
      res.initial_area_px = drop->area_px;
      res.centroid0_px = drop->centroid;
    } else {
      family = fragments.update(comps, f->index, rec.t_s);
    }
    rec.n_fragments = static_cast<int>(family.size());
    // The band: per live fragment, the thinnest neck holding its lobes together.
    for (const auto& fr : fragments.live()) {
      std::vector<int> lobes;
      for (std::size_t i = 0; i < bodies.lobes.size(); ++i)
        if (std::find(fr.labels.begin(), fr.labels.end(), bodies.lobes[i].body) != fr.labels.end())
          lobes.push_back(static_cast<int>(i));
      const double b = band_width_px(bodies, lobes);
      if (std::isfinite(b) && !(b >= rec.band_px)) {
        rec.band_px = b;
        rec.band_fragment = fr.id;
      }
      if (std::isfinite(b) && b < criterion_px && !band_below.count(fr.id))
        band_below[fr.id] = {f->index, rec.t_s};
    }
    rec.n_tracers = static_cast<int>(sg.tracers.size());
    bool border = false;
    for (int l : family) {
      const Component& c = comps.list[static_cast<std::size_t>(l - 1)];
      rec.droplet_area_px += c.area_px;
      border = border || c.touches_border;
    }
    const EdgePair edges = leading_edges(
        bottom_profile(comps.labels, family), s_.edges.slice_px, s_.edges.inset_slices,
        s_.edges.anchored_slices ? SliceGrid::Anchored : SliceGrid::Fixed);
    rec.left = edges.left;
    rec.right = edges.right;
    rec.narrow = edges.narrow;
    if (!started) {
      res.left0 = rec.left;
      res.right0 = rec.right;
      res.origin_px = s_.origin == OriginMode::BottomCentre
                          ? bottom_centre_origin(rec.left.px, rec.right.px)
                          : res.centroid0_px;
      started = true;
    }
    if (family.empty()) {
      rec.flag = EdgeFlag::NoDroplet;
    } else if (border) {
      rec.flag = EdgeFlag::Border;
    } else if (last_left.valid()) {
      // The credible move grows with the frames since the last trusted edges, so a run of
      // rejected frames cannot lock the tracker out.
      const double reach = jump_px * static_cast<double>(f->index - last_frame);
      if (cv::norm(rec.left.px - last_left.px) > reach ||
          cv::norm(rec.right.px - last_right.px) > reach)
        rec.flag = EdgeFlag::Jump;
    }
    if (rec.flag == EdgeFlag::Ok && rec.left.valid() && rec.right.valid()) {
      last_left = rec.left;
      last_right = rec.right;
      last_frame = f->index;
      rec.alpha_deg = splitting_angle_deg(res.origin_px, rec.left.px, rec.right.px);
      rec.y_h_px = mean_travel(res.left0.px, res.right0.px, rec.left.px, rec.right.px);
    }
    if (sinks.mask && (f->index - opt.first_frame) % s_.mask_stride == 0)
      sinks.mask(f->index, sg.mask);
    if (sinks.overlay)
      sinks.overlay->write(draw_overlay(f->image, sg.mask, rec, res.origin_px, sg.tracers));
    res.records.push_back(rec);
    res.last_frame = f->image;
    ++res.frames_read;
    progress.advance();
    if (rec.flag == EdgeFlag::Border) {
      res.stop_reason = "frame " + std::to_string(f->index) +
                        ": the droplet reached the image border (or the ROI edge); tracking "
                        "stopped there";
      break;
    }
  }
  progress.finish();
  if (!started) throw Error(src.name(), "no frames to track");
  if (res.frames_read < s_.fit.min_points && res.stop_reason.empty())
    throw Error(src.name(), "the clip has " + std::to_string(res.frames_read) +
                                " frames to track; the alpha(y_h) fit needs at least " +
                                std::to_string(s_.fit.min_points) + " (--fit-min-points)");
  res.last_frame = to_8bit(res.last_frame);
  res.splits = fragments.splits();
  if (const auto it = band_below.find(0); it != band_below.end()) {
    res.band_below_frame = it->second.first;
    res.band_below_time_s = it->second.second;
  }
  for (auto& e : res.splits)
    if (const auto it = band_below.find(e.parent); it != band_below.end()) {
      e.band_below_frame = it->second.first;
      e.band_below_time_s = it->second.second;
    }
  res.fragments = fragments.fragments();
  return res;
}

void analyse_repetition(RepetitionResult& run, const TrackerSettings& s, const Calibration& cal) {
  // The first split's α(y_h) ends where a daughter splits again: the outermost edges then
  // belong to granddaughters.
  long end = run.records.empty() ? -1 : run.records.back().frame;
  long first_split = -1;
  for (const auto& e : run.splits) {
    if (e.generation >= 2) end = std::min(end, e.frame - 1);
    if (e.generation == 1 && first_split < 0) first_split = e.frame;
  }
  run.fit_last_frame = end;
  run.no_split = first_split < 0;
  run.alpha = {};
  for (const auto& r : run.records) {
    if (r.frame > end || !r.usable() || !std::isfinite(r.alpha_deg)) continue;
    run.alpha.y_mm.push_back(r.y_h_px * cal.mm_per_px);
    run.alpha.alpha_deg.push_back(r.alpha_deg);
  }
  if (run.no_split && s.fit.require_split) {
    run.fit = {};
    run.fit.points = static_cast<int>(run.alpha.y_mm.size());
    run.fit.status =
        "no split detected: the droplet did not split, alpha is no splitting angle "
        "(--fit-without-split fits it anyway)";
  } else {
    run.fit = fit_splitting_angle(run.alpha.y_mm, run.alpha.alpha_deg, s.fit);
  }
  const long v_first =
      run.no_split ? (run.records.empty() ? 0 : run.records.front().frame) : first_split;
  run.velocities = edge_velocities(run.records, v_first, end, cal, s.min_velocity_frames);
  if (run.no_split && run.velocities.valid) {
    run.velocities.alpha_velocity_deg = kNaN;
    run.velocities.status = "no split: velocities over the whole clip, no splitting angle";
  }
}

}  // namespace gd::tracking
