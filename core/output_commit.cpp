#include "core/output_commit.hpp"

#include <cstdlib>
#include <fstream>
#include <random>
#include <system_error>

#include "core/error.hpp"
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

// The tool named in a folder's marker, or empty when the folder carries none.
std::string marker_tool(const fs::path& dir) {
  std::ifstream f(dir / kOutputMarker);
  std::string tool;
  if (f) std::getline(f, tool);
  return f ? (tool.empty() ? "granudrop" : tool) : std::string();
}

bool is_same_or_inside(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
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

void check_output_target(const fs::path& target_in, OutputKind kind, const std::string& tool) {
  const fs::path target = without_trailing_separator(target_in);
  const std::string where = target.string();
  std::error_code ec;
  if (const auto parent = target.parent_path(); !parent.empty() && !fs::is_directory(parent, ec))
    throw Error(where, "output folder " + parent.string() + " does not exist");
  const auto st = fs::symlink_status(target, ec);
  if (kind == OutputKind::Directory) {
    const fs::path abs = normalised_path(target);
    const fs::path cwd = normalised_path(fs::current_path(ec));
    if (is_same_or_inside(cwd, abs))
      throw Error(where,
                  "refusing to use the current folder or a folder above it as an output folder");
    if (const char* home = std::getenv("HOME"); home && *home && abs == normalised_path(home))
      throw Error(where, "refusing to use the home folder as an output folder");
    if (!fs::exists(st)) return;
    if (!fs::is_directory(st))
      throw Error(where, "exists and is not a folder; refusing to replace it with a folder");
    if (fs::is_empty(target, ec)) return;
    const std::string owner = marker_tool(target);
    if (owner.empty())
      throw Error(where,
                  "folder exists and holds files that granudrop did not write; refusing to "
                  "replace it (choose a new or empty folder)");
    if (!tool.empty() && owner != tool && owner != "granudrop")
      throw Error(where, "folder is an output of '" + owner + "', not of '" + tool +
                             "'; refusing to replace it");
    if (const auto foreign = foreign_entry(target))
      throw Error(where, "folder holds " + *foreign +
                             "; refusing to replace it (move that out, or choose a new folder)");
    return;
  }
  if (!fs::exists(st)) return;
  if (fs::is_directory(st)) throw Error(where, "is a folder; refusing to replace it with a file");
  if (!fs::is_regular_file(st) && !fs::is_symlink(st))
    throw Error(where, "exists and is not a regular file; refusing to replace it");
}

void commit_outputs(std::vector<PendingOutput>& entries, const std::string& tool) {
  struct Step {
    const PendingOutput* e;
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
    if (e.kind == OutputKind::Directory) write_output_manifest(e.partial, e.final_path.string());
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
