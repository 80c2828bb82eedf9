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

namespace gd {

namespace fs = std::filesystem;

namespace {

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

AtomicPath::AtomicPath(fs::path final_path, Kind kind, bool keep_extension, OutputCollector* set)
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
  PendingOutput e{partial_, final_, kind_, std::shared_ptr<OutputLock>(std::move(lock_))};
  if (set_) {
    set_->adopt(std::move(e));
  } else {
    std::vector<PendingOutput> one;
    one.push_back(std::move(e));
    commit_outputs(one, {});
  }
  committed_ = true;
}

void AtomicPath::discard() noexcept {
  std::error_code ec;
  fs::remove_all(partial_, ec);
  lock_.reset();
}

}  // namespace gd
