#include "tracking/settings.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace gd::tracking {

const char* to_string(Lighting l) {
  return l == Lighting::Front ? "front" : "back";
}

Lighting lighting_from_string(const std::string& s) {
  if (s == "front") return Lighting::Front;
  if (s == "back") return Lighting::Back;
  throw Error("--lighting", "must be 'front' or 'back', not '" + s + "'");
}

const char* to_string(OriginMode m) {
  return m == OriginMode::BottomCentre ? "bottom-centre" : "centre";
}

OriginMode origin_from_string(const std::string& s) {
  if (s == "bottom-centre" || s == "bottom-center" || s == "bottom")
    return OriginMode::BottomCentre;
  if (s == "centre" || s == "center") return OriginMode::Centre;
  throw Error("--origin", "must be 'bottom-centre' or 'centre', not '" + s + "'");
}

Threshold Threshold::parse(const std::string& text, const std::string& option) {
  if (text == "otsu" || text == "Otsu") return {true, 0.0};
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return {false, v};
  } catch (const std::exception&) {
    throw Error(option, "must be 'otsu' or a number, not '" + text + "'");
  }
}

std::string Threshold::describe() const {
  if (otsu) return "otsu";
  std::ostringstream s;
  s << "fixed " << value;
  return s.str();
}

void TrackerSettings::validate() const {
  const auto& g = segmentation;
  auto positive = [](double v, const char* key) {
    if (!(v > 0.0) || !std::isfinite(v)) throw Error(key, "must be a positive number");
  };
  positive(g.droplet_particle_mm, "--droplet-particle-mm");
  positive(g.bulk_particle_mm, "--bulk-particle-mm");
  positive(g.window_diameters, "--window");
  if (g.window_mm) positive(*g.window_mm, "--window-mm");
  positive(g.morphology_diameters, "--morphology");
  if (g.min_area_mm2 < 0.0) throw Error("--min-area", "must not be negative");
  if (!g.fraction.otsu && !(g.fraction.value > 0.0 && g.fraction.value < 1.0))
    throw Error("--fraction-threshold", "a fixed white fraction lies between 0 and 1");
  if (edges.slice_px < 1) throw Error("--slice", "must be at least 1 px");
  if (edges.inset_slices < 0) throw Error("--inset", "must not be negative");
  positive(edges.max_jump_mm, "--max-jump-mm");
  positive(band.join_diameters, "--band-join");
  positive(band.lobe_min_diameters, "band.lobe_min_diameters");
  if (!(band.lobe_persistence_diameters >= 0.0))
    throw Error("band.lobe_persistence_diameters", "must not be negative");
  positive(band.criterion_diameters, "--band-criterion");
  if (first_droplet < -1) throw Error("--droplet", "must be 'largest' or a number from 1");
  if (split_persist_frames < 1) throw Error("--split-persist", "must be at least 1 frame");
  if (split_rejoin_frames < 0) throw Error("--split-rejoin", "must not be negative");
  if (min_velocity_frames < 2) throw Error("--min-velocity-frames", "must be at least 2");
  if (fit.min_points < 4) throw Error("--fit-min-points", "the fit has 3 parameters: at least 4");
  if (fit.y_min_mm && fit.y_max_mm && !(*fit.y_max_mm > *fit.y_min_mm))
    throw Error("--fit-range", "the upper end must exceed the lower end");
  if (fit.min_decay_lengths < 0.0) throw Error("--fit-min-decays", "must not be negative");
  positive(fit.grid_step_mm, "--grid-step-mm");
  if (mask_stride < 1) throw Error("--mask-stride", "must be at least 1");
  if (mask_subsample < 1) throw Error("--mask-subsample", "must be at least 1");
}

nlohmann::json TrackerSettings::to_json() const {
  const auto& g = segmentation;
  nlohmann::json j;
  j["segmentation"] = {{"droplet_particle_mm", g.droplet_particle_mm},
                       {"bulk_particle_mm", g.bulk_particle_mm},
                       {"window_bulk_diameters", g.window_diameters},
                       {"window_mm", g.window_mm ? nlohmann::json(*g.window_mm) : nlohmann::json()},
                       {"white_threshold", g.white.describe()},
                       {"fraction_threshold", g.fraction.describe()},
                       {"fraction_otsu_bounds", {g.fraction_min, g.fraction_max}},
                       {"morphology_bulk_diameters", g.morphology_diameters},
                       {"min_area_mm2", g.min_area_mm2},
                       {"remove_tracers", g.remove_tracers},
                       {"lighting", to_string(g.lighting)}};
  j["edges"] = {{"slice_px", edges.slice_px},
                {"slice_grid", edges.anchored_slices ? "anchored" : "fixed"},
                {"inset_slices", edges.inset_slices},
                {"max_jump_mm", edges.max_jump_mm}};
  j["origin"] = to_string(origin);
  j["band"] = {{"join_droplet_diameters", band.join_diameters},
               {"lobe_min_droplet_diameters", band.lobe_min_diameters},
               {"lobe_persistence_droplet_diameters", band.lobe_persistence_diameters},
               {"criterion_droplet_diameters", band.criterion_diameters},
               {"close_sparse_texture", band.close_sparse_texture}};
  j["first_droplet"] = first_droplet == 0    ? nlohmann::json("the only one")
                       : first_droplet == -1 ? nlohmann::json("largest")
                                             : nlohmann::json(first_droplet);
  j["split_persist_frames"] = split_persist_frames;
  j["split_rejoin_frames"] = split_rejoin_frames;
  j["min_velocity_frames"] = min_velocity_frames;
  j["fit"] = {{"min_points", fit.min_points},
              {"y_min_mm", fit.y_min_mm ? nlohmann::json(*fit.y_min_mm) : nlohmann::json()},
              {"y_max_mm", fit.y_max_mm ? nlohmann::json(*fit.y_max_mm) : nlohmann::json()},
              {"min_decay_lengths", fit.min_decay_lengths},
              {"max_iterations", fit.max_iterations},
              {"require_split", fit.require_split},
              {"grid_step_mm", fit.grid_step_mm}};
  j["masks"] = {{"frame_stride", mask_stride}, {"subsample", mask_subsample}};
  return j;
}

PixelSettings pixels(const TrackerSettings& s, double mm_per_px) {
  if (!(mm_per_px > 0.0)) throw Error("calibration", "the tracker needs --scale (mm per px)");
  const auto& g = s.segmentation;
  auto odd = [](double v) {
    const int n = std::max(1, static_cast<int>(std::lround(v)));
    return n % 2 ? n : n + 1;
  };
  PixelSettings p{};
  p.bulk_px = g.bulk_particle_mm / mm_per_px;
  p.droplet_px = g.droplet_particle_mm / mm_per_px;
  p.window_px =
      std::max(3, odd(g.window_mm ? *g.window_mm / mm_per_px : g.window_diameters * p.bulk_px));
  p.morphology_px = odd(g.morphology_diameters * p.bulk_px);
  p.min_area_px = g.min_area_mm2 / (mm_per_px * mm_per_px);
  p.max_jump_px = s.edges.max_jump_mm / mm_per_px;
  return p;
}

}  // namespace gd::tracking
