#include "sim/io/umf_cache.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/content_hash.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/version.hpp"
#include "sim/io/umf_sweep.hpp"
#include "sim/scene/packing.hpp"

namespace gd::sim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "granudrop umf cache 1";

std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string brief(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

UmfRecord given_record(const Scenario& sc) {
  UmfRecord r;
  if (sc.gas.model == "none") return r;
  r.umf = sc.gas.Umf;
  r.U_over_Umf = sc.gas.U_over_Umf;
  if (sc.gas.U_over_Umf > 0 || sc.gas.Umf > 0) r.source = sc.umf.source;
  return r;
}

// An entry's contents, or the reason it may not be used.
struct Entry {
  bool ok = false;
  double umf = 0, mean_eps = 0;
  std::string problem;
};

Entry read_entry(const fs::path& file, const std::string& key) {
  Entry e;
  std::ifstream in(file);
  if (!in) {
    e.problem = "cannot read the Umf cache entry";
    return e;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    e.problem = "corrupt Umf cache entry (not valid JSON)";
    return e;
  }
  if (!j.is_object() || j.value("format", "") != kFormat || !j.contains("key") ||
      !j["key"].is_string() || !j.contains("umf_m_s") || !j["umf_m_s"].is_number() ||
      !j.contains("mean_eps") || !j["mean_eps"].is_number()) {
    e.problem = "corrupt Umf cache entry (fields missing or of the wrong type)";
    return e;
  }
  if (j["key"].get<std::string>() != key) {
    e.problem = "the Umf cache entry was made for other settings (its key differs)";
    return e;
  }
  // Its contents against their checksum: a digit changed in umf_m_s is otherwise a valid entry.
  if (!j.contains("checksum") || !j["checksum"].is_string()) {
    e.problem = "the Umf cache entry has no checksum (written before them)";
    return e;
  }
  const std::string sum = j["checksum"].get<std::string>();
  j.erase("checksum");
  if (fnv1a64_hex(j.dump()) != sum) {
    e.problem = "damaged Umf cache entry (its contents do not match their checksum)";
    return e;
  }
  e.umf = j["umf_m_s"].get<double>();
  e.mean_eps = j["mean_eps"].get<double>();
  if (!(e.umf > 0 && std::isfinite(e.umf) && e.umf < 100)) {
    e.problem = "corrupt Umf cache entry (umf_m_s = " + brief(e.umf) + " is not a velocity)";
    return e;
  }
  e.ok = true;
  return e;
}

void write_entry(const fs::path& file, const std::string& key, const Scenario& sc,
                 const UmfResult& res, double mean_eps) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["key"] = key;
  j["umf_m_s"] = res.umf;
  j["mean_eps"] = mean_eps;
  j["sweep"] = {{"u_max_m_s", sc.umf.u_max},
                {"u_min_m_s", sc.umf.u_min},
                {"points", sc.umf.points},
                {"relax_s", sc.umf.relax},
                {"version", kUmfSweepVersion}};
  j["particles"] = res.particles;
  j["weight_Pa"] = res.weight;
  j["plateau_Pa"] = res.plateau;
  for (const auto& p : res.points)
    j["points"].push_back(
        {{"U_m_s", p.U}, {"dp_Pa", p.dp}, {"mean_eps", p.mean_eps}, {"bed_height_m", p.height}});
  j["written_by"] = std::string("sim ") + std::string(gd::version());
  j["checksum"] = fnv1a64_hex(j.dump());  // of everything above (keys in sorted order)
  fs::create_directories(file.parent_path());
  AtomicPath out(file);
  write_file_checked(out.partial(), j.dump(2) + "\n", file.string());
  out.commit();
}

}  // namespace

std::string umf_cache_key(const Scenario& sc) {
  std::ostringstream k;
  k.precision(17);
  k << "granudrop umf sweep version " << kUmfSweepVersion << "\n";
  k << "packing method " << static_cast<int>(sc.packing.method) << "\n";
  switch (sc.packing.method) {
    case PackingMethod::Pour:
    case PackingMethod::Lattice:
      k << packing_key(sc);
      break;
    case PackingMethod::Particles:
      k << packing_key(sc);
      for (const auto& p : sc.particles)
        k << "particle " << p.type << " " << p.diameter << " " << p.position[0] << " "
          << p.position[1] << " " << p.position[2] << " " << p.velocity[0] << " " << p.velocity[1]
          << " " << p.velocity[2] << "\n";
      break;
    case PackingMethod::File: {
      // The file's identity: its path, size and modification time (a rewritten file is new).
      std::error_code ec;
      const fs::path abs = fs::absolute(sc.packing.file, ec);
      k << packing_key(sc) << "file " << abs.string() << " size "
        << fs::file_size(sc.packing.file, ec) << " mtime "
        << fs::last_write_time(sc.packing.file, ec).time_since_epoch().count() << "\n";
      break;
    }
  }
  const GasSettings& g = sc.gas;
  k << "gas model=" << g.model << " rho=" << g.density << " mu=" << g.viscosity
    << " cell=" << g.cell_size << " dt=" << g.dt << " coupling=" << g.coupling_interval
    << " drag=" << g.drag << " void_fraction=" << g.void_fraction << " alpha_min=" << g.alpha_min
    << " eps_clamp=" << g.eps_clamp << " tol=" << g.tolerance << " maxit=" << g.max_iterations
    << " preconditioner=" << g.preconditioner << " two_way=" << g.two_way << "\n";
  k << "sweep u_max=" << sc.umf.u_max << " u_min=" << sc.umf.u_min << " points=" << sc.umf.points
    << " relax=" << sc.umf.relax << "\n";
  return k.str();
}

fs::path umf_cache_file(const Scenario& sc, const fs::path& dir) {
  return dir / ("umf-" + fnv1a64_hex(umf_cache_key(sc)) + ".json");
}

UmfRecord peek_umf(const Scenario& sc, const fs::path& cache_dir) {
  if (!sc.umf.measure || sc.gas.model == "none") return given_record(sc);
  UmfRecord r;
  r.U_over_Umf = sc.gas.U_over_Umf;
  r.key_hash = fnv1a64_hex(umf_cache_key(sc));
  r.source = "will be measured";
  if (cache_dir.empty()) {
    r.note = "no cache (--no-cache or packing.cache = false): measured and not stored";
    return r;
  }
  r.cache_file = umf_cache_file(sc, cache_dir);
  if (!fs::exists(r.cache_file)) return r;
  const Entry e = read_entry(r.cache_file, umf_cache_key(sc));
  if (!e.ok) {
    r.note = e.problem;
    return r;
  }
  r.source = "cached";
  r.umf = e.umf;
  r.mean_eps = e.mean_eps;
  return r;
}

UmfRecord resolve_umf(const Scenario& sc, const fs::path& cache_dir, bool quiet) {
  if (!sc.umf.measure || sc.gas.model == "none") return given_record(sc);
  UmfRecord r = peek_umf(sc, cache_dir);
  if (r.source == "cached") {
    if (!quiet)
      std::cerr << "sim: Umf " << brief(r.umf) << " m/s from the cache (" << r.cache_file.string()
                << "), U = " << brief(r.U_over_Umf * r.umf) << " m/s\n";
    return r;
  }
  // Reported even with -q: a damaged cache is worth knowing about.
  if (!r.note.empty() && !r.cache_file.empty())
    std::cerr << "sim: warning: " << r.cache_file.string() << ": " << r.note
              << "; measuring Umf again\n";
  UmfOptions o;
  o.u_max = sc.umf.u_max;
  o.u_min = sc.umf.u_min;
  o.points = sc.umf.points;
  o.relax = sc.umf.relax;
  o.cache_dir = cache_dir;  // the packing the run will use comes from (and goes to) the cache
  o.quiet = quiet;
  const UmfResult res = umf_sweep(sc, o);
  if (!std::isfinite(res.umf) || !(res.umf > 0))
    throw Error::at_key(sc.file, "gas.Umf",
                        "\"measure\": the sweep from umf.u_max = " + brief(sc.umf.u_max) +
                            " to umf.u_min = " + brief(sc.umf.u_min) +
                            " m/s found no Umf (it needs points on both the fluidized plateau "
                            "and the packed branch): widen the range or lengthen umf.relax");
  r.source = "measured";
  r.umf = res.umf;
  r.mean_eps = res.points.empty() ? 0.0 : res.points.back().mean_eps;
  std::string stored;
  if (!cache_dir.empty()) {
    try {
      write_entry(r.cache_file, umf_cache_key(sc), sc, res, r.mean_eps);
      stored = ", cached in " + r.cache_file.string();
    } catch (const Error& e) {
      // Another run writing the same entry, or a read-only cache: this run still has its Umf.
      std::cerr << "sim: warning: " << e.what() << " (the Umf is not cached)\n";
    }
  }
  if (!quiet)
    std::cerr << "sim: Umf " << brief(r.umf) << " m/s measured (sweep " << brief(sc.umf.u_max)
              << " -> " << brief(sc.umf.u_min) << " m/s, " << sc.umf.points << " points, "
              << brief(sc.umf.relax) << " s each; mean eps " << brief(r.mean_eps) << ")" << stored
              << ", U = " << brief(r.U_over_Umf * r.umf) << " m/s\n";
  return r;
}

std::vector<std::string> umf_overrides(const UmfRecord& r) {
  if (r.source != "measured" && r.source != "cached") return {};
  return {"gas.Umf=" + exact(r.umf), "umf.source=\"" + r.source + "\""};
}

void add_umf_json(nlohmann::json& gas, const UmfRecord& r) {
  nlohmann::json u;
  u["source"] = r.source;
  if (r.umf > 0) u["value_m_s"] = r.umf;
  if (r.U_over_Umf > 0) u["U_over_Umf"] = r.U_over_Umf;
  if (r.umf > 0 && r.U_over_Umf > 0) u["U_m_s"] = r.umf * r.U_over_Umf;
  if (r.mean_eps > 0) u["mean_eps"] = r.mean_eps;
  if (!r.key_hash.empty()) u["cache_key_hash"] = r.key_hash;
  if (!r.cache_file.empty()) u["cache_file"] = r.cache_file.string();
  if (!r.note.empty()) u["note"] = r.note;
  gas["Umf"] = u;
  // U of a "measure" scenario is known only once Umf is: the cached value's, or not yet.
  if (r.source == "cached") gas["U_m_s"] = r.umf * r.U_over_Umf;
  if (r.source == "will be measured") gas["U_m_s"] = nullptr;
}

Scenario with_umf(const Scenario& sc, const UmfRecord& r) {
  const auto extra = umf_overrides(r);
  if (extra.empty()) return sc;
  std::vector<std::string> o = sc.overrides;
  o.insert(o.end(), extra.begin(), extra.end());
  return parse_scenario(sc.text, sc.file, o);
}

std::map<std::string, std::string> umf_attributes(const Scenario& resolved, const UmfRecord& r) {
  const UmfRecord g = given_record(resolved);
  std::map<std::string, std::string> a;
  a[kUmfAttrValue] = g.umf > 0 ? exact(g.umf) : "";
  a[kUmfAttrSource] = g.source;
  a[kUmfAttrRatio] = g.U_over_Umf > 0 ? exact(g.U_over_Umf) : "";
  const bool swept = g.source == "measured" || g.source == "cached";
  a[kUmfAttrMeanEps] = swept && r.mean_eps > 0 ? exact(r.mean_eps) : "";
  a[kUmfAttrKey] = swept ? r.key_hash : "";
  return a;
}

std::map<std::string, std::string> umf_attributes_of_parts(const fs::path& parts) {
  std::error_code ec;
  fs::path newest;
  for (const auto& e : fs::directory_iterator(parts, ec)) {
    const std::string n = e.path().filename().string();
    // checkpoint-NNNNNN.h5 only: not a partial or a damaged one set aside.
    if (n.rfind("checkpoint-", 0) == 0 && n.size() == 20 && e.path().extension() == ".h5" &&
        (newest.empty() || n > newest.filename().string()))
      newest = e.path();
  }
  if (newest.empty()) return {};
  try {
    const H5Reader h(newest);
    const std::string ov = h.has_attribute("/", "scenario_overrides")
                               ? h.string_attribute("/", "scenario_overrides")
                               : std::string();
    auto overrides = split_overrides(ov);
    const Scenario sc =
        parse_scenario(h.string_attribute("/", "scenario"), newest.string(), overrides);
    UmfRecord r;
    // The key is the unresolved scenario's: without the two overrides with_umf appended.
    if (sc.umf.source != "given" && overrides.size() >= 2) {
      overrides.resize(overrides.size() - 2);
      r.key_hash = fnv1a64_hex(umf_cache_key(
          parse_scenario(h.string_attribute("/", "scenario"), newest.string(), overrides)));
    }
    return umf_attributes(sc, r);
  } catch (const Error&) {
    return {};  // the resumption itself reports what is wrong with the checkpoint
  }
}

UmfRecord read_umf_record(const fs::path& run_file) {
  const H5Reader h(run_file);
  const auto num = [](const std::string& s) { return s.empty() ? 0.0 : std::stod(s); };
  if (h.has_attribute("/", kUmfAttrSource)) {
    UmfRecord r;
    r.source = h.string_attribute("/", kUmfAttrSource);
    r.umf = num(h.string_attribute("/", kUmfAttrValue));
    r.U_over_Umf = num(h.string_attribute("/", kUmfAttrRatio));
    r.mean_eps = num(h.string_attribute("/", kUmfAttrMeanEps));
    r.key_hash = h.string_attribute("/", kUmfAttrKey);
    return r;
  }
  if (!h.has_attribute("/", "scenario"))
    throw Error(run_file.string(), "not a sim run file (no stored scenario)");
  const std::string overrides = h.has_attribute("/", "scenario_overrides")
                                    ? h.string_attribute("/", "scenario_overrides")
                                    : std::string();
  const Scenario sc = parse_scenario(h.string_attribute("/", "scenario"),
                                     run_file.string() + " (scenario)", split_overrides(overrides));
  return given_record(sc);
}

}  // namespace gd::sim
