#pragma once
// Reads a scenario's TOML table key by key and remembers which keys it used, so that after
// reading, any key nobody asked for — a typo, a key of another version — is an error naming
// it: `scenario.toml: types.bulk.diamter: unknown key (did you mean 'diameter'?)`.
#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace gd::sim {

class TomlReader {
 public:
  static constexpr double kMaxMagnitude = 1e15;

  // `file` names the source in errors.
  TomlReader(const toml::table& root, std::string file);

  // Dotted keys ("types.bulk.diameter"). A present key of the wrong type is an error; an
  // absent one gives the default (or, for the required forms, an error). Every number is
  // finite and within ±kMaxMagnitude (no SI quantity of a run comes near it), so nothing
  // downstream divides by, rounds or multiplies an inf, a NaN or a 1e300.
  double number(const std::string& key, double fallback);
  double number(const std::string& key);
  std::optional<double> optional_number(const std::string& key);
  long integer(const std::string& key, long fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::optional<std::array<double, 3>> vector3(const std::string& key);
  bool has(const std::string& key);
  // True when the key is present and holds a string (keys that take a number or a word).
  bool is_string(const std::string& key);
  // Names of the sub-tables of a table (e.g. the types), sorted; marks the table as used.
  std::vector<std::string> table_keys(const std::string& key);
  // Length of an array of tables ("particles"), 0 if absent; marks the array as used.
  std::size_t array_size(const std::string& key);
  // Same as number() etc. for element `index` of an array of tables: key "particles[3].x".
  const toml::table* array_table(const std::string& key, std::size_t index);

  // Throws for the first key (in sorted order) no read touched.
  void reject_unknown() const;

  // file: key: reason
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const;
  const std::string& file() const { return file_; }

 private:
  const toml::node* find(const std::string& key);
  void mark(const std::string& key);
  void check_node(const toml::node& n, const std::string& path) const;
  const toml::table& root_;
  std::string file_;
  std::set<std::string> used_;
  std::set<std::string> known_;  // every key asked for, present or not (for suggestions)
};

// Applies `key=value` overrides (the CLI's --set) to a table: the value is parsed as TOML
// (`1e-5`, `true`, `"text"`, `[1, 2, 3]`), or taken as a string when it does not parse.
void apply_override(toml::table& root, const std::string& assignment);

}  // namespace gd::sim
