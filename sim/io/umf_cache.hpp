#pragma once
// gas.Umf = "measure" (README `## sim`, docs/umf-cache.md): before a run, the scenario's own
// packing goes through `sim umf`'s defluidization sweep (sim/io/umf_sweep.hpp, [umf] keys for
// its range and relaxation) and U = gas.U_over_Umf × the Umf found. The result is kept in the
// packing cache folder as `umf-<hash>.json`, keyed by everything that changes it (the packing
// key, the gas settings the sweep uses, the sweep's settings and kUmfSweepVersion), so the next
// run with the same key reads it instead of sweeping again.
//
// A resolved scenario carries the value as two --set overrides (gas.Umf=<value>,
// umf.source="measured"|"cached"): they are stored in run.h5 with the scenario, so a resumed
// run, `sim render` and every other reader of the stored scenario see the same U.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sim/scene/scenario.hpp"

namespace gd::sim {

// Bump when the sweep or how Umf is found from it changes, so old cache entries are not reused.
inline constexpr int kUmfSweepVersion = 1;

// run.h5 root attributes (text, as every provenance attribute) naming the Umf of the run.
inline constexpr const char* kUmfAttrValue = "umf_m_s";           // %.17g
inline constexpr const char* kUmfAttrSource = "umf_source";       // given | measured | cached
inline constexpr const char* kUmfAttrRatio = "umf_U_over_Umf";    // %.17g, or "" when U given
inline constexpr const char* kUmfAttrMeanEps = "umf_mean_eps";    // "" unless measured/cached
inline constexpr const char* kUmfAttrKey = "umf_cache_key_hash";  // 16 hex digits, or ""

struct UmfRecord {
  // "given" (a number in the scenario), "measured", "cached", or, from peek_umf only,
  // "will be measured"; "none" when the scenario has no gas or gives gas.U.
  std::string source = "none";
  double umf = 0;         // [m/s]; 0 when unknown
  double U_over_Umf = 0;  // 0 when gas.U is given
  double mean_eps = 0;    // the bed's mean ε at the sweep's lowest U (cells with ε < 0.7)
  std::string key_hash;   // 16 hex digits of the cache key ("" for a given Umf)
  std::filesystem::path cache_file;  // the entry read or written ("" when none)
  std::string note;                  // why a cache entry was not used (corrupt, stale), for check
};

// The canonical text of what the sweep's Umf depends on; its hash names the cache entry and the
// text itself is stored in it and compared (rules out hash collisions).
std::string umf_cache_key(const Scenario& sc);
std::filesystem::path umf_cache_file(const Scenario& sc, const std::filesystem::path& dir);

// What a run would do, without sweeping: the given value, the cached one, or "will be measured"
// (with `note` saying why an existing entry would not be used).
UmfRecord peek_umf(const Scenario& sc, const std::filesystem::path& cache_dir);

// For gas.Umf = "measure": reads the cache entry or runs the sweep (and writes the entry unless
// cache_dir is empty), and says which on stderr in one line. A corrupt entry is reported and
// measured again, never used. Returns source "given"/"none" for a scenario that needs nothing.
UmfRecord resolve_umf(const Scenario& sc, const std::filesystem::path& cache_dir, bool quiet);

// The --set overrides that make a "measure" scenario the resolved one (empty when nothing to do).
std::vector<std::string> umf_overrides(const UmfRecord& r);

// `sim check`'s view of the record: source, value, cache entry and note, into a JSON object
// (gas.Umf); gas.U_m_s becomes null while Umf is still to be measured.
void add_umf_json(nlohmann::json& gas, const UmfRecord& r);

// The scenario with the record's overrides applied (the scenario itself when there are none).
Scenario with_umf(const Scenario& sc, const UmfRecord& r);

// The run.h5 attributes of a resolved scenario (as provenance extras).
std::map<std::string, std::string> umf_attributes(const Scenario& resolved, const UmfRecord& r);
// The attributes for `sim run --resume` of the run whose parts folder this is: from the stored
// scenario of its newest checkpoint (value, source, ratio and key hash; the mean ε is not stored
// there). Empty when there is nothing readable.
std::map<std::string, std::string> umf_attributes_of_parts(const std::filesystem::path& parts);

// The record a run file carries: its umf_* attributes, or, for a file without them (a resumed
// run, whose provenance is the resuming process's), the stored scenario and its overrides.
UmfRecord read_umf_record(const std::filesystem::path& run_file);

}  // namespace gd::sim
