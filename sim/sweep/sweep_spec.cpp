#include "sim/sweep/sweep_spec.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "core/content_hash.hpp"
#include "core/error.hpp"
#include "core/suggest.hpp"
#include "sim/scene/scenario.hpp"

namespace gd::sim::sweep {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTopKeys = {"base",  "name", "repetitions", "seed",
                                           "seeds", "set",  "grid",        "cases"};

// A scenario key and the value a job gives it.
struct Assignment {
  std::string key;
  const toml::node* value;  // into the sweep file's table, which outlives the expansion
};

struct Case {
  std::string name;  // empty: unnamed (the sweep has no cases, or the case gave none)
  std::string base;
  std::string label;  // "case K" in errors, empty when the sweep has no cases
  std::vector<Assignment> set;
};

// Doubles in their shortest form that reads back to the same bits ("0.9", not toml++'s
// "0.90000000000000002"), always with a '.' or an exponent so they stay floats.
std::string float_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// The TOML text of one value ("0.9", "\"koch_hill\"", "[1, 2]").
std::string literal(const toml::node& n) {
  if (const auto* d = n.as_floating_point()) return float_text(d->get());
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + literal(*a->get(i));
    return out + "]";
  }
  toml::table t;
  t.insert("v", n);
  std::ostringstream s;
  s << toml::toml_formatter(t, toml::format_flags::none);
  std::string out = s.str();
  const auto eq = out.find('=');
  out = eq == std::string::npos ? out : out.substr(eq + 1);
  const auto b = out.find_first_not_of(" \t"), e = out.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : out.substr(b, e - b + 1);
}

std::string key_text(const std::string& k) {
  const bool bare = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (bare) return k;
  return literal(toml::value<std::string>(k));
}

// A scenario table as TOML: plain keys first, then [sub.tables] and [[arrays.of.tables]].
void emit(std::ostream& out, const toml::table& t, const std::string& path) {
  bool header = path.empty();
  const auto open = [&] {
    if (!header) out << "\n[" << path << "]\n";
    header = true;
  };
  for (const auto& [k, v] : t) {
    const bool table_array = v.is_array_of_tables() && !v.as_array()->empty();
    if (v.is_table() || table_array) continue;
    open();
    out << key_text(std::string(k.str())) << " = " << literal(v) << "\n";
  }
  for (const auto& [k, v] : t) {
    const std::string sub = (path.empty() ? "" : path + ".") + key_text(std::string(k.str()));
    if (const auto* st = v.as_table()) {
      emit(out, *st, sub);
    } else if (v.is_array_of_tables() && !v.as_array()->empty()) {
      for (const auto& e : *v.as_array()) {
        out << "\n[[" << sub << "]]\n";
        for (const auto& [ek, ev] : *e.as_table())
          out << key_text(std::string(ek.str())) << " = " << literal(ev) << "\n";
      }
    }
  }
}

// Leaves of a table as dotted keys (`[grid] gas.U_over_Umf = [...]` and
// `[grid.gas] U_over_Umf = [...]` are the same key).
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table())
      flatten(*sub, key, out);
    else
      out.emplace_back(key, &v);
  }
}

// Sets a dotted key in a scenario table, as `--set` does.
void assign(toml::table& root, const std::string& key, const toml::node& value,
            const std::string& where) {
  toml::table* t = &root;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (dot == std::string::npos) {
      t->insert_or_assign(part, value);
      return;
    }
    toml::node* n = t->get(part);
    if (!n) {
      t->insert(part, toml::table{});
      n = t->get(part);
    }
    if (!n->is_table()) throw Error(where + ": " + key, "'" + part + "' is not a table");
    t = n->as_table();
    start = dot + 1;
  }
}

// Folder names: letters, digits, '.', '+', '-', '_'; anything else becomes '-'.
std::string safe_name(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '+' || c == '-' || c == '_';
    out += ok ? c : '-';
  }
  while (!out.empty() && out.front() == '.') out.erase(out.begin());  // no hidden folders
  return out.empty() ? "x" : out;
}

std::string value_label(const toml::node& n) {
  if (const auto* s = n.as_string()) return s->get();
  return literal(n);
}

std::string read_text(const fs::path& p, const std::string& where) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw Error(where, "cannot read " + p.string());
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A preset name (no folder, no extension) or a path relative to the sweep file.
fs::path resolve_base(const std::string& base, const fs::path& sweep_file,
                      const fs::path& presets_dir, const std::string& where) {
  if (base.empty()) throw Error(where + ": base", "empty");
  const fs::path p(base);
  if (!p.has_parent_path() && !p.has_extension()) {
    const fs::path f = presets_dir / (base + ".toml");
    if (fs::is_regular_file(f)) return f;
    std::vector<std::string> known;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(presets_dir, ec))
      if (e.path().extension() == ".toml") known.push_back(e.path().stem().string());
    throw Error(where + ": base", "no preset '" + base + "' in " + presets_dir.string() +
                                      did_you_mean(base, known) + " (`sim presets` lists them)");
  }
  const fs::path f = p.is_relative() ? sweep_file.parent_path() / p : p;
  if (!fs::is_regular_file(f)) throw Error(where + ": base", "no such file: " + f.string());
  return f;
}

// A base's relative paths name files beside it; the job's scenario lives elsewhere.
void absolutise_paths(toml::table& root, const fs::path& base_file) {
  auto* packing = root["packing"].as_table();
  if (!packing) return;
  for (const char* k : {"file", "cache_dir"})
    if (auto* s = (*packing)[k].as_string();
        s && !s->get().empty() && fs::path(s->get()).is_relative())
      *s = fs::absolute(base_file.parent_path() / s->get()).lexically_normal().string();
}

long read_int(const toml::table& root, const std::string& key, long fallback, long min,
              const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return fallback;
  const auto* v = n->as_integer();
  if (!v) throw Error::at_key(file, key, "expected an integer");
  if (v->get() < min) throw Error::at_key(file, key, "must be >= " + std::to_string(min));
  return static_cast<long>(v->get());
}

std::string read_string(const toml::table& root, const std::string& key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return {};
  const auto* v = n->as_string();
  if (!v) throw Error::at_key(file, key, "expected a string");
  return v->get();
}

std::vector<Assignment> read_assignments(const toml::table& t, const std::string& where,
                                         const std::set<std::string>& reserved) {
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  flatten(t, "", leaves);
  std::vector<Assignment> out;
  for (const auto& [k, v] : leaves) {
    if (reserved.count(k)) continue;
    if (k == "run.seed")
      throw Error(where + ": run.seed",
                  "the sweep sets it (keys seed, seeds and repetitions, docs/sweep.md)");
    out.push_back({k, v});
  }
  return out;
}

}  // namespace

std::string content_hash(std::string_view bytes) {
  return fnv1a64_hex(bytes);
}

Spec parse_spec(const std::string& text, const fs::path& file_in, const fs::path& presets_dir) {
  const fs::path file = file_in;
  const std::string fname = file.string();
  toml::table root;
  try {
    root = toml::parse(text, fname);
  } catch (const toml::parse_error& e) {
    throw Error(fname + ":" + std::to_string(e.source().begin.line) + ":" +
                    std::to_string(e.source().begin.column),
                std::string(e.description()));
  }
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (std::find(kTopKeys.begin(), kTopKeys.end(), key) == kTopKeys.end())
      throw Error::at_key(fname, key,
                          "unknown key" + did_you_mean(key, kTopKeys) +
                              " (a sweep file has base, name, repetitions, seed, seeds, [set], "
                              "[grid] and [[cases]]; scenario keys go under those)");
  }
  Spec spec;
  spec.file = file;
  spec.hash = content_hash(text);
  spec.name = read_string(root, "name", fname);
  if (spec.name.empty()) spec.name = file.stem().string();
  spec.repetitions = static_cast<int>(read_int(root, "repetitions", 1, 1, fname));
  if (spec.repetitions > 100000) throw Error::at_key(fname, "repetitions", "at most 100000");
  spec.seed = static_cast<std::uint64_t>(read_int(root, "seed", 1, 0, fname));
  const std::string seeds = read_string(root, "seeds", fname);
  if (!seeds.empty() && seeds != "per_repetition" && seeds != "per_job")
    throw Error::at_key(fname, "seeds",
                        "expected \"per_repetition\" or \"per_job\", got \"" + seeds + "\"");
  spec.seed_per_job = seeds == "per_job";
  const std::string base = read_string(root, "base", fname);

  std::vector<Assignment> common;
  if (const toml::node* n = root.get("set")) {
    if (!n->is_table()) throw Error::at_key(fname, "set", "expected a table of scenario keys");
    common = read_assignments(*n->as_table(), fname + ": set", {});
  }

  // The grid: keys in sorted order (toml++ keeps them sorted), each with its list of values.
  std::vector<std::pair<std::string, std::vector<const toml::node*>>> grid;
  if (const toml::node* n = root.get("grid")) {
    if (!n->is_table()) throw Error::at_key(fname, "grid", "expected a table of scenario keys");
    std::vector<std::pair<std::string, const toml::node*>> leaves;
    flatten(*n->as_table(), "", leaves);
    for (const auto& [k, v] : leaves) {
      const auto* arr = v->as_array();
      if (!arr || arr->empty())
        throw Error::at_key(fname, "grid." + k, "expected a non-empty list of values");
      if (k == "run.seed")
        throw Error::at_key(fname, "grid.run.seed",
                            "the sweep sets it (keys seed, seeds and repetitions)");
      std::vector<const toml::node*> values;
      for (const auto& x : *arr) values.push_back(&x);
      grid.emplace_back(k, std::move(values));
    }
  }

  std::vector<Case> cases;
  if (const toml::node* n = root.get("cases")) {
    const auto* arr = n->as_array();
    if (!arr || !arr->is_array_of_tables() || arr->empty())
      throw Error::at_key(fname, "cases", "expected [[cases]] tables");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const auto& t = *arr->get(i)->as_table();
      Case c;
      c.label = "case " + std::to_string(i + 1);
      const std::string where = fname + ": " + c.label;
      c.name = read_string(t, "name", where);
      c.base = read_string(t, "base", where);
      if (c.base.empty()) c.base = base;
      if (c.base.empty())
        throw Error(where + ": base", "missing: give base at the top of the file or in the case");
      c.set = read_assignments(t, where, {"name", "base"});
      for (const auto& a : c.set) {
        for (const auto& [gk, gv] : grid)
          if (gk == a.key) throw Error(where + ": " + a.key, "also a key of [grid]");
      }
      cases.push_back(std::move(c));
    }
  } else {
    if (base.empty())
      throw Error::at_key(fname, "base", "missing: the scenario the jobs start from");
    cases.push_back({"", base, "", {}});
  }
  for (const auto& a : common) {
    for (const auto& [gk, gv] : grid)
      if (gk == a.key) throw Error(fname + ": set: " + a.key, "also a key of [grid]");
  }

  std::size_t points = 1;
  for (const auto& [k, v] : grid) {
    points *= v.size();
    if (points * cases.size() * static_cast<std::size_t>(spec.repetitions) > 1000000)
      throw Error::at_key(fname, "grid", "more than 1,000,000 jobs");
  }

  // Each base is read and validated once, alone, so its own errors name its own file.
  std::map<std::string, std::pair<fs::path, toml::table>> bases;
  std::set<std::string> names;
  for (const Case& c : cases) {
    const std::string where = c.label.empty() ? fname : fname + ": " + c.label;
    if (!bases.count(c.base)) {
      const fs::path bf = resolve_base(c.base, file, presets_dir, where);
      (void)load_scenario(bf);
      const std::string btext = read_text(bf, bf.string());
      toml::table bt = toml::parse(btext, bf.string());
      absolutise_paths(bt, bf);
      bases.emplace(c.base, std::make_pair(bf, std::move(bt)));
    }
    const auto& [base_file, base_table] = bases.at(c.base);
    for (std::size_t p = 0; p < points; ++p) {
      // Grid point p: the first key varies slowest.
      std::vector<std::pair<std::string, const toml::node*>> point;
      std::size_t rest = p, stride = points;
      for (const auto& [k, values] : grid) {
        stride /= values.size();
        point.emplace_back(k, values[rest / stride]);
        rest %= stride;
      }
      for (int r = 1; r <= spec.repetitions; ++r) {
        Job job;
        job.base = c.base;
        job.base_file = base_file;
        job.repetition = r;
        const std::uint64_t index = spec.jobs.size();
        job.seed =
            spec.seed_per_job ? spec.seed + index : spec.seed + static_cast<std::uint64_t>(r - 1);
        if (job.seed > static_cast<std::uint64_t>(std::numeric_limits<long>::max()))
          throw Error::at_key(fname, "seed", "too large");
        std::string name;
        const auto add = [&](const std::string& part) { name += (name.empty() ? "" : "_") + part; };
        if (cases.size() > 1 || !c.name.empty())
          add(safe_name(c.name.empty() ? "case" + c.label.substr(5) : c.name));
        for (const auto& [k, v] : point) {
          const auto dot = k.rfind('.');
          add(safe_name(k.substr(dot == std::string::npos ? 0 : dot + 1)) + "-" +
              safe_name(value_label(*v)));
        }
        add(std::string("r").append(std::to_string(r)));
        // Distinct values may clean up to one name ("a b", "a_b"): number the later ones.
        std::string unique = name;
        for (int dup = 2; names.count(unique); ++dup)
          unique = std::string(name).append("-").append(std::to_string(dup));
        names.insert(unique);
        job.name = unique;

        toml::table t = base_table;
        const auto apply = [&](const std::string& key, const toml::node& v,
                               const std::string& where_key) {
          assign(t, key, v, where_key);
          job.overrides.push_back(key + "=" + literal(v));
        };
        for (const auto& a : common) apply(a.key, *a.value, fname + ": set");
        for (const auto& a : c.set) apply(a.key, *a.value, where);
        for (const auto& [k, v] : point) apply(k, *v, fname + ": grid");
        apply("run.seed", toml::value<int64_t>(static_cast<int64_t>(job.seed)), fname);

        std::ostringstream text;
        text << "# sim sweep: job " << job.name << " of " << fname << " (sweep " << spec.hash
             << ")\n# base: " << base_file.string() << "\n# overrides:";
        for (const auto& o : job.overrides) text << " " << o;
        text << "\n";
        emit(text, t, "");
        job.scenario = text.str();
        // The checks of `sim check`, on the very text the job runs.
        try {
          const Scenario sc = parse_scenario(job.scenario, where);
          if (sc.packing.method == PackingMethod::File && !fs::is_regular_file(sc.packing.file))
            throw Error::at_key(where, "packing.file", "no such file: " + sc.packing.file.string());
          job.dt = sc.dt;
          job.duration = sc.duration;
        } catch (const Error& e) {
          if (point.empty()) throw;
          // Name the grid value when the key is a grid key, else the job (its name holds them).
          for (const auto& [k, v] : point)
            if (e.where() == where + ": " + k)
              throw Error(e.where(), e.reason() + " (grid value " + literal(*v) + ")");
          throw Error(e.where(), e.reason() + " (job " + job.name + ")");
        }
        spec.jobs.push_back(std::move(job));
      }
    }
  }
  return spec;
}

Spec load_spec(const fs::path& file, const fs::path& presets_dir) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw Error(file.string(), "cannot read the sweep file");
  std::stringstream s;
  s << f.rdbuf();
  return parse_spec(s.str(), file, presets_dir);
}

}  // namespace gd::sim::sweep
