#include "core/calibration.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/mat_file.hpp"
#include "core/number_text.hpp"
#include "core/output_set.hpp"
#include "core/suggest.hpp"

namespace gd {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

cv::Point2d Calibration::to_mm(cv::Point2d px) const {
  if (world_map) {
    const auto& a = *world_map;
    return {a[0] + a[1] * px.x + a[2] * px.y, a[3] + a[4] * px.x + a[5] * px.y};
  }
  if (!has_scale()) return {kNaN, kNaN};
  const double dy = y_up ? origin_px.y - px.y : px.y - origin_px.y;
  return {(px.x - origin_px.x) * mm_per_px, dy * mm_per_px};
}

cv::Point2d Calibration::velocity_mm_s(cv::Point2d d) const {
  if (!has_scale() || !has_fps()) return {kNaN, kNaN};
  if (world_map) {
    const auto& a = *world_map;
    return {(a[1] * d.x + a[2] * d.y) * fps, (a[4] * d.x + a[5] * d.y) * fps};
  }
  const double k = mm_per_px * fps;
  return {d.x * k, (y_up ? -d.y : d.y) * k};
}

double Calibration::length_mm(double px) const {
  return has_scale() ? px * mm_per_px : kNaN;
}

double Calibration::time_s(long frame) const {
  return has_fps() ? static_cast<double>(frame) / fps : kNaN;
}

nlohmann::json Calibration::to_json() const {
  nlohmann::json j;
  j["mm_per_px"] = has_scale() ? nlohmann::json(mm_per_px) : nlohmann::json(nullptr);
  j["fps"] = has_fps() ? nlohmann::json(fps) : nlohmann::json(nullptr);
  j["origin_px"] = {origin_px.x, origin_px.y};
  j["y_direction"] = y_up ? "up" : "down";
  if (world_map) j["world_map_mm"] = *world_map;
  return j;
}

Calibration Calibration::from_json(const nlohmann::json& j, const std::string& where) {
  Calibration c;
  try {
    if (!j.is_object()) throw Error(where, "calibration is not a JSON object");
    if (j.contains("mm_per_px") && !j["mm_per_px"].is_null())
      c.mm_per_px = j["mm_per_px"].get<double>();
    if (j.contains("fps") && !j["fps"].is_null()) c.fps = j["fps"].get<double>();
    if (j.contains("origin_px"))
      c.origin_px = {j["origin_px"].at(0).get<double>(), j["origin_px"].at(1).get<double>()};
    if (j.contains("y_direction")) c.y_up = j["y_direction"].get<std::string>() == "up";
    if (j.contains("world_map_mm")) c.world_map = j["world_map_mm"].get<std::array<double, 6>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(where, std::string("calibration: ") + e.what());
  }
  return c;
}

std::string Calibration::summary() const {
  std::ostringstream s;
  s << "mm_per_px=" << (has_scale() ? std::to_string(mm_per_px) : "unknown")
    << " fps=" << (has_fps() ? std::to_string(fps) : "unknown") << " origin_px=" << origin_px.x
    << "," << origin_px.y << " y_direction=" << (y_up ? "up" : "down");
  if (world_map) {
    const auto& a = *world_map;
    s << " world_map_mm=" << a[0] << "," << a[1] << "," << a[2] << ";" << a[3] << "," << a[4] << ","
      << a[5];
  }
  return s.str();
}

void Calibration::validate(const std::string& where) const {
  if (!(mm_per_px >= 0.0) || !std::isfinite(mm_per_px))
    throw Error::at_key(where, "mm_per_px", "must be a positive number");
  if (!(fps >= 0.0) || !std::isfinite(fps))
    throw Error::at_key(where, "fps", "must be a positive number");
  if (!std::isfinite(origin_px.x) || !std::isfinite(origin_px.y))
    throw Error::at_key(where, "origin_px", "must be finite");
  if (world_map) {
    for (double v : *world_map)
      if (!std::isfinite(v)) throw Error::at_key(where, "world map", "must be finite");
    const auto& a = *world_map;
    if (!(std::abs(a[1] * a[5] - a[2] * a[4]) > 0))
      throw Error::at_key(where, "world map", "is singular (maps the image onto a line)");
  }
}

void Calibration::require_similarity(const std::string& where) const {
  if (world_map)
    throw Error(where,
                "calibrated with a world map (MATPIV's worldco.mat): this tool needs a "
                "scale, an origin and a y direction (--scale, --origin-px, --y-up)");
}

Calibration Calibration::from_matpiv_worldco(const std::string& path, double mm_per_unit) {
  const MatReader in(path);
  if (!in.has("comap")) throw Error(path, "no variable 'comap' (not MATPIV's worldco.mat)");
  const MatArray m = in.read("comap");
  if (m.dims != std::vector<std::size_t>{3, 2})
    throw Error(path + ": comap", "must be 3×2 (MATPIV's linear world map)");
  // Column-major 3×2: column 1 is xw's coefficients, column 2 yw's. MATPIV's pixels are 1-based:
  // our pixel x is its x − 1, which moves the constant terms by one step of each slope.
  const auto at = [&](int row, int col) { return m.data[static_cast<std::size_t>(col * 3 + row)]; };
  Calibration c;
  std::array<double, 6> a{};
  for (int col = 0; col < 2; ++col) {
    const double c0 = at(0, col), cx = at(1, col), cy = at(2, col);
    a[static_cast<std::size_t>(3 * col)] = mm_per_unit * (c0 + cx + cy);
    a[static_cast<std::size_t>(3 * col + 1)] = mm_per_unit * cx;
    a[static_cast<std::size_t>(3 * col + 2)] = mm_per_unit * cy;
  }
  c.world_map = a;
  c.mm_per_px = std::sqrt(std::abs(a[1] * a[5] - a[2] * a[4]));
  c.validate(path);
  return c;
}

Calibration Calibration::from_toml(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream what;
    what << "line " << e.source().begin.line << ": " << e.description();
    throw Error(path, what.str());
  }
  const toml::table* t = &root;
  if (auto* sub = root["calibration"].as_table()) t = sub;
  Calibration c;
  for (const auto& [key, node] : *t) {
    const std::string k(key.str());
    const toml::node& value = node;  // clang 14 cannot capture a structured binding
    auto number = [&]() {
      const auto v = value.value<double>();
      if (!v) throw Error::at_key(path, k, "must be a number");
      if (!std::isfinite(*v)) throw Error::at_key(path, k, "must be a finite number");
      return *v;
    };
    if (k == "mm_per_px" || k == "scale") {
      c.mm_per_px = number();
      if (!(c.mm_per_px > 0) || !std::isfinite(c.mm_per_px))
        throw Error::at_key(path, k, "must be a finite number > 0");
    } else if (k == "fps") {
      c.fps = number();
      if (!(c.fps > 0) || !std::isfinite(c.fps))
        throw Error::at_key(path, k, "must be a finite number > 0");
    } else if (k == "origin_px") {
      const auto* arr = node.as_array();
      if (!arr || arr->size() != 2 || !arr->get(0)->value<double>() ||
          !arr->get(1)->value<double>())
        throw Error::at_key(path, k, "must be [x, y]");
      c.origin_px = {*arr->get(0)->value<double>(), *arr->get(1)->value<double>()};
      if (!std::isfinite(c.origin_px.x) || !std::isfinite(c.origin_px.y))
        throw Error::at_key(path, k, "must be [x, y] with finite numbers");
    } else if (k == "y_direction") {
      auto v = node.value<std::string>();
      if (!v || (*v != "up" && *v != "down"))
        throw Error::at_key(path, k, "must be \"up\" or \"down\"");
      c.y_up = *v == "up";
    } else {
      throw Error::at_key(path, k,
                          "unknown key" + did_you_mean(k, {"mm_per_px", "scale", "fps", "origin_px",
                                                           "y_direction"}));
    }
  }
  c.validate(path);
  return c;
}

std::string calibration_sidecar(const std::string& footage) {
  std::filesystem::path p(footage);
  if (!p.has_filename()) p = p.parent_path();  // "frames/" -> "frames"
  return p.string() + ".calibration.toml";
}

void write_calibration_sidecar(const std::string& path, const Calibration& c, OutputSet* outputs) {
  AtomicPath out(path, AtomicPath::Kind::File, false, outputs);
  std::ostringstream t;
  t << "# The calibration of the footage beside this file, read by every granudrop tool when no\n"
       "# calibration is given (flags override it).\n";
  if (c.has_scale()) t << "mm_per_px = " << format_number(c.mm_per_px) << "\n";
  if (c.has_fps()) t << "fps = " << format_number(c.fps) << "\n";
  t << "origin_px = [" << format_number(c.origin_px.x) << ", " << format_number(c.origin_px.y)
    << "]\ny_direction = \"" << (c.y_up ? "up" : "down") << "\"\n";
  write_file_checked(out.partial(), t.str(), path);
  out.commit();
}

}  // namespace gd
