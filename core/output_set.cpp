#include "core/output_set.hpp"

#include <random>
#include <system_error>

#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_lock.hpp"
#include "core/output_manifest.hpp"

namespace gd {

namespace fs = std::filesystem;

fs::path normalised_path(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) abs = fs::absolute(p).lexically_normal();
  if (abs.filename().empty()) abs = abs.parent_path();
  return abs;
}

fs::path without_trailing_separator(const fs::path& p) {
  return p.has_filename() || !p.has_parent_path() ? p : p.parent_path();
}

namespace {

bool inside(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i)
    if (i == inner.end() || *i != *o) return false;
  return true;
}

// A name beside `p` that does not exist, for moving an old target aside.
fs::path aside_name(const fs::path& p) {
  std::random_device rd;
  std::mt19937_64 rng(rd());
  for (int i = 0; i < 1000; ++i) {
    fs::path c = p;
    c += ".replaced-" + std::to_string(rng() % 1000000000ull);
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(c, ec))) return c;
  }
  throw Error(p.string(), "cannot find a free name to move the old output aside");
}

}  // namespace

OutputSet::OutputSet(std::string tool) : tool_(std::move(tool)) {}

OutputSet::~OutputSet() {
  if (committed_) return;
  std::error_code ec;
  for (const auto& e : entries_) fs::remove_all(e.partial, ec);
}

void OutputSet::add_input(const fs::path& input) {
  const fs::path n = normalised_path(input);
  inputs_.push_back(n);
  for (const auto& o : declared_)
    if (o == n)
      throw Error(input.string(), "is both an input and an output; refusing to overwrite it");
}

void OutputSet::check_against_inputs(const fs::path& output_in, AtomicPath::Kind kind) const {
  const fs::path output = without_trailing_separator(output_in);
  const fs::path n = normalised_path(output);
  for (const auto& in : inputs_) {
    if (n == in) throw Error(output.string(), "is an input of this run; refusing to overwrite it");
    if (kind == AtomicPath::Kind::Directory && (inside(in, n) || n == in.parent_path()))
      throw Error(output.string(), "holds an input of this run (" + in.filename().string() +
                                       "); refusing to use it as an output folder");
  }
}

void OutputSet::declare(const fs::path& output_in, AtomicPath::Kind kind) {
  if (output_in.empty()) throw Error("output", "empty output path");
  const fs::path output = without_trailing_separator(output_in);
  const fs::path n = normalised_path(output);
  for (const auto& d : declared_)
    if (d == n) throw Error(output.string(), "is given twice as an output");
  check_against_inputs(output, kind);
  check_output_target(output, kind, tool_);
  declared_.push_back(n);
}

void OutputSet::claim(const fs::path& output_in, AtomicPath::Kind kind) {
  const fs::path output = without_trailing_separator(output_in);
  const fs::path n = normalised_path(output);
  for (const auto& c : claimed_)
    if (c == n) throw Error(output.string(), "is given twice as an output");
  check_against_inputs(output, kind);
  check_output_target(output, kind, tool_);
  claimed_.push_back(n);
}

void OutputSet::commit() {
  commit_entries(entries_, tool_);
  committed_ = true;
}

void OutputSet::commit_entries(std::vector<Entry>& entries, const std::string& tool) {
  struct Step {
    const Entry* e;
    fs::path aside;  // where the old target went; empty when there was none
    bool placed = false;
  };
  std::vector<Step> steps;
  steps.reserve(entries.size());
  auto undo = [&] {
    std::error_code ec;
    for (auto it = steps.rbegin(); it != steps.rend(); ++it) {
      if (it->placed) fs::rename(it->e->final_path, it->e->partial, ec);
      if (!it->aside.empty()) fs::rename(it->aside, it->e->final_path, ec);
    }
  };
  // What this run wrote, so that a later replacement can tell the user's own files apart.
  for (const auto& e : entries)
    if (e.kind == AtomicPath::Kind::Directory)
      write_output_manifest(e.partial, e.final_path.string());
  try {
    for (const auto& e : entries) {
      Step s{&e, {}};
      std::error_code ec;
      if (fs::exists(fs::symlink_status(e.final_path, ec))) {
        // The target may have changed since the run began; check it again before touching it.
        check_output_target(e.final_path, e.kind, tool);
        s.aside = aside_name(e.final_path);
        fs::rename(e.final_path, s.aside, ec);
        if (ec)
          throw Error(e.final_path.string(),
                      "cannot move the earlier output aside: " + ec.message());
      }
      steps.push_back(s);
      fs::rename(e.partial, e.final_path, ec);
      if (ec)
        throw Error(e.final_path.string(),
                    "cannot rename the finished output into place: " + ec.message());
      steps.back().placed = true;
    }
  } catch (...) {
    undo();
    throw;
  }
  std::error_code ec;
  for (const auto& s : steps)
    if (!s.aside.empty()) fs::remove_all(s.aside, ec);
  for (auto& e : entries) e.lock.reset();
}

}  // namespace gd
