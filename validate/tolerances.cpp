#include "validate/tolerances.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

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
      {"alpha_rms_floor_deg", &Tolerances::alpha_rms_floor_deg},
      {"trajectory_floor_mm", &Tolerances::trajectory_floor_mm},
      {"null_factor", &Tolerances::null_factor},
  };
  return m;
}

toml::table parse_text(const std::string& text, const std::string& path) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw Error(path, "line " + std::to_string(e.source().begin.line) + ": " +
                          std::string(e.description()));
  }
}

double number(const std::string& path, const std::string& key, const toml::node& v) {
  const auto d = v.value<double>();
  if (!d || !std::isfinite(*d) || *d < 0.0) throw Error::at_key(path, key, "must be a number ≥ 0");
  return *d;
}

// A [null] table's entries into `null` (replacing those of the same metric) and its
// `repetitions` into `repetitions`.
void read_null(const toml::table& root, const std::string& path,
               std::map<std::string, double>& null, double& repetitions) {
  if (auto* t = root["null"].as_table()) {
    for (const auto& [k, v] : *t) {
      const std::string key(k.str());
      if (key == "repetitions") {
        const double n = number(path, "null.repetitions", v);
        if (n < 2 || n != std::floor(n))
          throw Error::at_key(path, "null.repetitions", "must be a whole number ≥ 2");
        repetitions = n;
        continue;
      }
      const auto& ids = Tolerances::null_keys();
      if (std::find(ids.begin(), ids.end(), key) == ids.end()) {
        std::vector<std::string> known = ids;
        known.push_back("repetitions");
        throw Error::at_key(path, "null." + key, "unknown metric" + did_you_mean(key, known));
      }
      null[key] = number(path, "null." + key, v);
    }
  } else if (root.contains("null")) {
    throw Error::at_key(path, "null", "must be a table of metric ids");
  }
}

// Reads a tolerances file's text into `tol`: its keys at the top level or in [tolerances], and a
// [null] table whose entries replace those of the same metric.
void read_table_text(const std::string& text, const std::string& path, Tolerances& tol) {
  const toml::table root = parse_text(text, path);
  read_null(root, path, tol.null_rms, tol.null_repetitions);
  const toml::table* t = &root;
  if (auto* sub = root["tolerances"].as_table()) {
    for (const auto& [k, v] : root)
      if (k.str() != "tolerances" && k.str() != "null")
        throw Error(path, "with a [tolerances] table, only [null] may stand beside it");
    t = sub;
  }
  for (const auto& [k, v] : *t) {
    const std::string key(k.str());
    if (t == &root && key == "null") continue;
    auto it = std::find_if(members().begin(), members().end(),
                           [&](const auto& m) { return m.first == key; });
    if (it == members().end())
      throw Error::at_key(path, key,
                          "unknown metric tolerance" + did_you_mean(key, Tolerances::keys()));
    tol.*(it->second) = number(path, key, v);
  }
  if (tol.mask_iou_min > 1.0) throw Error::at_key(path, "mask_iou_min", "must be within 0..1");
  if (tol.circle_radius_mm <= 0.0) throw Error::at_key(path, "circle_radius_mm", "must be > 0");
}

}  // namespace

std::vector<std::string> Tolerances::keys() {
  std::vector<std::string> k;
  for (const auto& [name, m] : members()) k.push_back(name);
  return k;
}

const std::vector<std::string>& Tolerances::null_keys() {
  static const std::vector<std::string> k = {
      "mask_iou", "trajectory_rms", "alpha_rms", "alpha_asym",     "split_count", "split_times",
      "v_vert",   "v_hor",          "piv_rms",   "vortex_centres", "circle_speed"};
  return k;
}

namespace {

struct ShippedNull {
  std::map<std::string, double> rms;
  double repetitions = 2;
};

const ShippedNull& shipped() {
  // Parsed once: the compiled-in text cannot change while the program runs.
  static const ShippedNull s = [] {
    const std::string path = "validate/default_tolerances.toml";
    ShippedNull n;
    read_null(parse_text(kShippedTolerancesToml, path), path, n.rms, n.repetitions);
    return n;
  }();
  return s;
}

}  // namespace

std::map<std::string, double> Tolerances::shipped_null() {
  return shipped().rms;
}

double Tolerances::shipped_null_repetitions() {
  return shipped().repetitions;
}

nlohmann::json Tolerances::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, m] : members()) j[name] = this->*m;
  j["null"] = null_rms;
  j["null"]["repetitions"] = null_repetitions;
  return j;
}

Tolerances Tolerances::from_toml(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error(path, "cannot read");
  std::stringstream text;
  text << f.rdbuf();
  return from_toml_text(text.str(), path);
}

Tolerances Tolerances::from_toml_text(const std::string& text, const std::string& source) {
  Tolerances tol;
  read_table_text(text, source, tol);
  return tol;
}

}  // namespace gd::validate
