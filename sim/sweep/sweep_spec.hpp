#pragma once
// A sweep file (docs/sweep.md): a base scenario (a preset or a path), a grid (cartesian product)
// and/or a list of cases over scenario keys, and repetitions with seeds derived from the file.
// load_spec() expands it into jobs, each a complete scenario text that is validated by the code
// of `sim check` before anything runs, so a bad key or value stops the whole sweep up front.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gd::sim::sweep {

struct Job {
  std::string name;                    // the folder under DIR/jobs; unique in the sweep
  std::string base;                    // the base as the sweep file names it
  std::filesystem::path base_file;     // where it was read from
  std::vector<std::string> overrides;  // `key=value` (TOML values) in `sim run --set` form
  int repetition = 1;                  // 1-based
  std::uint64_t seed = 1;              // run.seed (also the last of the overrides)
  std::string scenario;                // the complete scenario, as DIR/jobs/<name>/scenario.toml
  double dt = 0, duration = 0;         // [s], for progress and the interrupted time
};

struct Spec {
  std::filesystem::path file;
  std::string hash;  // of the file's bytes (content_hash)
  std::string name;  // `name`, else the file's stem (the Slurm job name)
  int repetitions = 1;
  std::uint64_t seed = 1;     // the first seed
  bool seed_per_job = false;  // seeds = "per_job" instead of "per_repetition"
  std::vector<Job> jobs;      // cases x grid points x repetitions, repetitions innermost
};

// Reads, expands and validates a sweep file; presets are looked up in `presets_dir`. Every
// problem is a gd::Error naming the file and the key: `sweep.toml: key: reason`, or
// `sweep.toml: case K: key: reason` for a key of case K (1-based).
Spec load_spec(const std::filesystem::path& file, const std::filesystem::path& presets_dir);
Spec parse_spec(const std::string& text, const std::filesystem::path& file,
                const std::filesystem::path& presets_dir);

// FNV-1a, 64 bits, as 16 hex digits: identifies a sweep file's contents (not a security hash).
std::string content_hash(std::string_view bytes);

}  // namespace gd::sim::sweep
