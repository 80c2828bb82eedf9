#include "core/error.hpp"

namespace gd {

namespace {
std::string compose(const std::string& where, const std::string& reason) {
  return where.empty() ? reason : where + ": " + reason;
}
}  // namespace

Error::Error(std::string where, std::string reason)
    : std::runtime_error(compose(where, reason)),
      where_(std::move(where)),
      reason_(std::move(reason)) {}

Error Error::at_frame(const std::string& file, long frame, std::string reason) {
  return Error(file + ": frame " + std::to_string(frame), std::move(reason));
}

Error Error::at_key(const std::string& file, const std::string& key, std::string reason) {
  return Error(file.empty() ? key : file + ": " + key, std::move(reason));
}

}  // namespace gd
