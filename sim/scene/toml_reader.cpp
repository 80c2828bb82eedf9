#include "sim/scene/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/suggest.hpp"

namespace gd::sim {

namespace {

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

// A key without its array indices: "particles[3].x" -> "particles[].x".
std::string generic_key(const std::string& key) {
  std::string g;
  for (char c : key) {
    if (c == ']') {
      while (!g.empty() && g.back() != '[') g.pop_back();
      g += ']';
    } else {
      g += c;
    }
  }
  return g;
}

std::string readable(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

}  // namespace

TomlReader::TomlReader(const toml::table& root, std::string file)
    : root_(root), file_(std::move(file)) {}

void TomlReader::fail(const std::string& key, const std::string& reason) const {
  throw Error::at_key(file_, key, reason);
}

const toml::node* TomlReader::find(const std::string& key) {
  // Known keys, without array indices: "particles[3].x" is known as "particles[].x".
  const std::string generic = generic_key(key);
  std::string prefix;
  for (const std::string& part : split(generic)) {
    prefix = prefix.empty() ? part : prefix + "." + part;
    known_.insert(prefix);
  }
  // "particles[3].x" addresses element 3 of an array of tables.
  const toml::node* n = &root_;
  for (const std::string& part : split(key)) {
    std::string name = part;
    long index = -1;
    if (const auto lb = part.find('['); lb != std::string::npos) {
      name = part.substr(0, lb);
      index = std::stol(part.substr(lb + 1));
    }
    const toml::table* t = n->as_table();
    if (!t) return nullptr;
    n = t->get(name);
    if (!n) return nullptr;
    if (index >= 0) {
      const toml::array* a = n->as_array();
      if (!a || static_cast<std::size_t>(index) >= a->size()) return nullptr;
      n = a->get(static_cast<std::size_t>(index));
    }
  }
  return n;
}

void TomlReader::mark(const std::string& key) {
  // A key marks its parents too, so a table that holds only used keys is not unknown itself.
  std::string prefix;
  for (const std::string& part : split(key)) {
    prefix = prefix.empty() ? part : prefix + "." + part;
    used_.insert(prefix);
  }
}

bool TomlReader::has(const std::string& key) {
  return find(key) != nullptr;
}

bool TomlReader::is_string(const std::string& key) {
  const toml::node* n = find(key);
  return n && n->is_string();
}

std::optional<double> TomlReader::optional_number(const std::string& key) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  mark(key);
  const auto v = n->value<double>();
  if (!v || !(n->is_floating_point() || n->is_integer()))
    fail(key, "expected a number, got " + type_name(*n));
  if (!std::isfinite(*v)) fail(key, "must be a finite number (got " + readable(*v) + ")");
  if (std::abs(*v) > kMaxMagnitude)
    fail(key, readable(*v) + " is beyond any physical value of this key (at most " +
                  readable(kMaxMagnitude) + " in SI units)");
  return *v;
}

double TomlReader::number(const std::string& key, double fallback) {
  return optional_number(key).value_or(fallback);
}

double TomlReader::number(const std::string& key) {
  const auto v = optional_number(key);
  if (!v) fail(key, "missing (a number is required)");
  return *v;
}

long TomlReader::integer(const std::string& key, long fallback) {
  const toml::node* n = find(key);
  if (!n) return fallback;
  mark(key);
  if (!n->is_integer()) fail(key, "expected an integer, got " + type_name(*n));
  return static_cast<long>(*n->value<std::int64_t>());
}

bool TomlReader::boolean(const std::string& key, bool fallback) {
  const toml::node* n = find(key);
  if (!n) return fallback;
  mark(key);
  if (!n->is_boolean()) fail(key, "expected true or false, got " + type_name(*n));
  return *n->value<bool>();
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) {
  const toml::node* n = find(key);
  if (!n) return fallback;
  mark(key);
  if (!n->is_string()) fail(key, "expected a string, got " + type_name(*n));
  return *n->value<std::string>();
}

std::optional<std::array<double, 3>> TomlReader::vector3(const std::string& key) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  mark(key);
  const toml::array* a = n->as_array();
  std::array<double, 3> v{};
  if (!a || a->size() != 3) fail(key, "expected an array of 3 numbers");
  for (std::size_t i = 0; i < 3; ++i) {
    const toml::node* e = a->get(i);
    if (!e || !(e->is_floating_point() || e->is_integer()))
      fail(key, "expected an array of 3 numbers");
    v[i] = *e->value<double>();
    if (!std::isfinite(v[i]) || std::abs(v[i]) > kMaxMagnitude)
      fail(key, "expected an array of 3 finite numbers within ±" + readable(kMaxMagnitude) +
                    " (got " + readable(v[i]) + ")");
  }
  return v;
}

std::vector<std::string> TomlReader::table_keys(const std::string& key) {
  std::vector<std::string> names;
  const toml::node* n = find(key);
  if (!n) return names;
  mark(key);
  const toml::table* t = n->as_table();
  if (!t) fail(key, "expected a table, got " + type_name(*n));
  for (const auto& [k, v] : *t) {
    if (!v.is_table()) fail(key + "." + std::string(k.str()), "expected a table");
    names.emplace_back(k.str());
    mark(key + "." + names.back());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::size_t TomlReader::array_size(const std::string& key) {
  const toml::node* n = find(key);
  if (!n) return 0;
  mark(key);
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) fail(key, "expected an array of tables ([[" + key + "]])");
  return a->size();
}

const toml::table* TomlReader::array_table(const std::string& key, std::size_t index) {
  const std::string k = key + "[" + std::to_string(index) + "]";
  const toml::node* n = find(k);
  if (n) mark(k);
  return n ? n->as_table() : nullptr;
}

void TomlReader::check_node(const toml::node& n, const std::string& path) const {
  const bool container = n.is_table() || (n.is_array() && n.as_array()->is_array_of_tables());
  // A known table whose keys are all unknown is reported by its keys, not as a whole.
  // A value where a table of settings belongs (`--set run=3`): say so, not "did you mean 'run'".
  if (!path.empty() && !used_.count(path) && !container) {
    const std::string g = generic_key(path) + ".";
    const auto above = known_.lower_bound(g);
    if (above != known_.end() && above->compare(0, g.size(), g) == 0)
      fail(path, "is a table of settings ([" + generic_key(path) + "]), not one value");
  }
  if (!path.empty() && !used_.count(path) && !(container && known_.count(path))) {
    // Suggest the closest known sibling key.
    const std::string generic = generic_key(path);
    const auto dot = generic.rfind('.');
    const std::string parent = dot == std::string::npos ? "" : generic.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? generic : generic.substr(dot + 1);
    std::string best;
    std::size_t best_d = 3;
    for (const auto& u : known_) {
      const auto ud = u.rfind('.');
      if ((ud == std::string::npos ? "" : u.substr(0, ud)) != parent) continue;
      const std::string ul = ud == std::string::npos ? u : u.substr(ud + 1);
      if (const auto d = edit_distance(leaf, ul); d < best_d) {
        best_d = d;
        best = ul;
      }
    }
    fail(path, best.empty() ? "unknown key" : "unknown key (did you mean '" + best + "'?)");
  }
  if (const toml::table* t = n.as_table()) {
    for (const auto& [k, v] : *t)
      check_node(v, path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()));
  } else if (const toml::array* a = n.as_array(); a && a->is_array_of_tables()) {
    for (std::size_t i = 0; i < a->size(); ++i)
      if (const toml::table* et = a->get(i)->as_table())
        for (const auto& [k, v] : *et)
          check_node(v, path + "[" + std::to_string(i) + "]." + std::string(k.str()));
  }
}

void TomlReader::reject_unknown() const {
  check_node(root_, "");
}

void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw Error("--set " + assignment, "expected key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (key.find('[') != std::string::npos)
    throw Error("--set " + key, "array elements cannot be set from the command line");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // a bare word: take it as a string
  }
  const auto parts = split(key);
  for (const auto& p : parts)
    if (p.empty() || p.find_first_of(" \t") != std::string::npos)
      throw Error("--set " + key,
                  "an empty or spaced part in the key (keys read like run.duration)");
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) throw Error("--set " + key, "'" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  const toml::node* old = t->get(parts.back());
  if (old && old->is_table() && !parsed.get("v")->is_table()) {
    const toml::table& sub = *old->as_table();
    const std::string example =
        sub.empty() ? ""
                    : ", e.g. --set " + key + "." + std::string(sub.begin()->first.str()) + "=…";
    throw Error("--set " + key,
                "is a table of settings, not one value: set one of its keys" + example);
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

}  // namespace gd::sim
