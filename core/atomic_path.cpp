#include "core/atomic_path.hpp"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <random>
#include <system_error>

#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_lock.hpp"
#include "core/output_manifest.hpp"
#include "core/output_set.hpp"

namespace gd {

namespace fs = std::filesystem;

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

// Partial names this module makes for `final_`: "name.partial-XXXXXX", "stem.partial-XXXXXX.ext"
// and the fixed "name.partial" of earlier versions. Only these are ever removed as stale.
bool is_stale_partial_of(const fs::path& entry, const fs::path& final_path) {
  const std::string e = entry.filename().string();
  const std::string name = final_path.filename().string();
  const std::string stem = final_path.stem().string(), ext = final_path.extension().string();
  auto starts = [&](const std::string& p) { return e.rfind(p, 0) == 0; };
  auto ends = [&](const std::string& s) {
    return e.size() >= s.size() && e.compare(e.size() - s.size(), s.size(), s) == 0;
  };
  if (e == name + ".partial") return true;
  if (starts(name + ".partial-") && e.size() == name.size() + 15) return true;
  if (!ext.empty() && starts(stem + ".partial-") && ends(ext) &&
      e.size() == stem.size() + 15 + ext.size())
    return true;
  return false;
}

}  // namespace

void check_output_target(const fs::path& target_in, AtomicPath::Kind kind,
                         const std::string& tool) {
  const fs::path target = without_trailing_separator(target_in);
  const std::string where = target.string();
  std::error_code ec;
  if (const auto parent = target.parent_path(); !parent.empty() && !fs::is_directory(parent, ec))
    throw Error(where, "output folder " + parent.string() + " does not exist");
  const auto st = fs::symlink_status(target, ec);
  if (kind == AtomicPath::Kind::Directory) {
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

AtomicPath::AtomicPath(fs::path final_path, Kind kind, bool keep_extension, OutputSet* set)
    : final_(std::move(final_path)), kind_(kind), set_(set) {
  if (final_.empty()) throw Error("output", "empty output path");
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" -> "out"
  if (final_.empty() || final_.filename() == "." || final_.filename() == "..")
    throw Error(final_.empty() ? "output" : final_.string(),
                "refusing to use the current folder or a folder above it as an output");
  const std::string tool = set_ ? set_->tool() : std::string();
  if (set_)
    set_->claim(final_, kind_);
  else
    check_output_target(final_, kind_, tool);
  lock_ = std::make_unique<OutputLock>(final_);

  // Partials left by a killed run of this output are ours to clear, now that we hold its lock.
  std::error_code ec;
  const fs::path dir = final_.parent_path().empty() ? fs::path(".") : final_.parent_path();
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (is_stale_partial_of(e.path(), final_)) fs::remove_all(e.path(), ec);

  std::string templ;
  int suffix = 0;
  if (keep_extension && final_.has_extension()) {
    templ =
        (dir / (final_.stem().string() + ".partial-XXXXXX" + final_.extension().string())).string();
    suffix = static_cast<int>(final_.extension().string().size());
  } else {
    templ = (dir / (final_.filename().string() + ".partial-XXXXXX")).string();
  }
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (kind_ == Kind::Directory) {
    if (suffix != 0) {  // mkdtemp takes no suffix
      templ = (dir / (final_.filename().string() + ".partial-XXXXXX")).string();
      buf.assign(templ.begin(), templ.end());
      buf.push_back('\0');
    }
    if (!::mkdtemp(buf.data()))
      throw Error(final_.string(), "cannot create a working folder: " + describe_errno(errno));
    partial_ = buf.data();
    ::chmod(partial_.c_str(), 0755);  // mkdtemp makes it 0700; outputs are for everyone
    write_file_checked(partial_ / kOutputMarker, (tool.empty() ? "granudrop" : tool) + "\n",
                       final_.string());
  } else {
    const int fd = ::mkstemps(buf.data(), suffix);
    if (fd < 0)
      throw Error(final_.string(), "cannot create a working file: " + describe_errno(errno));
    ::fchmod(fd, 0644);
    ::close(fd);
    partial_ = buf.data();
  }
}

AtomicPath::AtomicPath(AtomicPath&& other) noexcept
    : final_(std::move(other.final_)),
      partial_(std::move(other.partial_)),
      kind_(other.kind_),
      set_(other.set_),
      lock_(std::move(other.lock_)),
      committed_(other.committed_),
      active_(other.active_) {
  other.active_ = false;
}

AtomicPath::~AtomicPath() {
  if (active_ && !committed_) discard();
}

void AtomicPath::commit() {
  if (committed_) return;
  std::error_code ec;
  if (!fs::exists(partial_, ec)) throw Error(final_.string(), "nothing was written");
  OutputSet::Entry e{partial_, final_, kind_, std::shared_ptr<OutputLock>(std::move(lock_))};
  if (set_) {
    set_->adopt(std::move(e));
  } else {
    std::vector<OutputSet::Entry> one;
    one.push_back(std::move(e));
    OutputSet::commit_entries(one, {});
  }
  committed_ = true;
}

void AtomicPath::discard() noexcept {
  std::error_code ec;
  fs::remove_all(partial_, ec);
  lock_.reset();
}

}  // namespace gd
