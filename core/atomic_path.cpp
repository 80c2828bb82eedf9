#include "core/atomic_path.hpp"

#include <system_error>

#include "core/error.hpp"

namespace gd {

namespace fs = std::filesystem;

AtomicPath::AtomicPath(fs::path final_path, Kind kind, bool keep_extension)
    : final_(std::move(final_path)), kind_(kind) {
  if (final_.empty()) throw Error("output", "empty output path");
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" -> "out"
  partial_ = final_;
  if (keep_extension && final_.has_extension())
    partial_.replace_filename(final_.stem().string() + ".partial" + final_.extension().string());
  else
    partial_ += ".partial";
  std::error_code ec;
  if (const auto parent = final_.parent_path(); !parent.empty() && !fs::is_directory(parent))
    throw Error(final_.string(), "output folder " + parent.string() + " does not exist");
  fs::remove_all(partial_, ec);
  if (kind_ == Kind::Directory && !fs::create_directory(partial_, ec))
    throw Error(final_.string(), "cannot create " + partial_.string() + ": " + ec.message());
}

AtomicPath::AtomicPath(AtomicPath&& other) noexcept
    : final_(std::move(other.final_)),
      partial_(std::move(other.partial_)),
      kind_(other.kind_),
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
  if (kind_ == Kind::Directory && fs::exists(final_)) fs::remove_all(final_, ec);
  fs::rename(partial_, final_, ec);
  if (ec)
    throw Error(final_.string(), "cannot rename from " + partial_.string() + ": " + ec.message());
  committed_ = true;
}

void AtomicPath::discard() noexcept {
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

}  // namespace gd
