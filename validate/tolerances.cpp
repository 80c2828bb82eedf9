#include "validate/tolerances.hpp"

#include <algorithm>
#include <cmath>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/suggest.hpp"

namespace gd::validate {

namespace {

// One table from key to member, so reading, writing and listing cannot disagree.
const std::vector<std::pair<std::string, double Tolerances::*>>& members() {
  static const std::vector<std::pair<std::string, double Tolerances::*>> m = {
      {"mask_iou_min", &Tolerances::mask_iou_min},
      {"trajectory_rms_mm", &Tolerances::trajectory_rms_mm},
      {"alpha_rms_deg", &Tolerances::alpha_rms_deg},
      {"alpha_asym_sigma", &Tolerances::alpha_asym_sigma},
      {"alpha_asym_floor_deg", &Tolerances::alpha_asym_floor_deg},
      {"split_count", &Tolerances::split_count},
      {"split_time_s", &Tolerances::split_time_s},
      {"velocity_relative", &Tolerances::velocity_relative},
      {"velocity_floor_mm_s", &Tolerances::velocity_floor_mm_s},
      {"piv_rms_relative", &Tolerances::piv_rms_relative},
      {"piv_rms_floor_mm_s", &Tolerances::piv_rms_floor_mm_s},
      {"vortex_centre_mm", &Tolerances::vortex_centre_mm},
      {"circle_speed_relative", &Tolerances::circle_speed_relative},
      {"circle_radius_mm", &Tolerances::circle_radius_mm},
      {"piv_region_mm", &Tolerances::piv_region_mm},
      {"paper_time_s", &Tolerances::paper_time_s},
      {"paper_speed_relative", &Tolerances::paper_speed_relative},
      {"paper_motion_mm", &Tolerances::paper_motion_mm},
  };
  return m;
}

}  // namespace

std::vector<std::string> Tolerances::keys() {
  std::vector<std::string> k;
  for (const auto& [name, m] : members()) k.push_back(name);
  return k;
}

nlohmann::json Tolerances::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, m] : members()) j[name] = this->*m;
  return j;
}

Tolerances Tolerances::from_toml(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw Error(path, "line " + std::to_string(e.source().begin.line) + ": " +
                          std::string(e.description()));
  }
  const toml::table* t = &root;
  if (auto* sub = root["tolerances"].as_table()) {
    if (root.size() != 1)
      throw Error(path, "with a [tolerances] table, nothing else may be at the top level");
    t = sub;
  }
  Tolerances tol;
  for (const auto& [k, v] : *t) {
    const std::string key(k.str());
    auto it = std::find_if(members().begin(), members().end(),
                           [&](const auto& m) { return m.first == key; });
    if (it == members().end())
      throw Error::at_key(path, key, "unknown metric tolerance" + did_you_mean(key, keys()));
    const auto d = v.value<double>();
    if (!d || !std::isfinite(*d) || *d < 0.0)
      throw Error::at_key(path, key, "must be a number ≥ 0");
    tol.*(it->second) = *d;
  }
  if (tol.mask_iou_min > 1.0) throw Error::at_key(path, "mask_iou_min", "must be within 0..1");
  if (tol.circle_radius_mm <= 0.0) throw Error::at_key(path, "circle_radius_mm", "must be > 0");
  return tol;
}

}  // namespace gd::validate
