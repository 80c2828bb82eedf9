#pragma once
// The project's one exception type: every failure says what went wrong and where (file, frame,
// key), so each CLI can print `tool: error: <where>: <reason>` (docs/architecture.md, Conventions).
#include <stdexcept>
#include <string>

namespace gd {

class Error : public std::runtime_error {
 public:
  Error(std::string where, std::string reason);

  // `file: frame N` — for failures tied to one frame of a clip.
  static Error at_frame(const std::string& file, long frame, std::string reason);
  // `file: key` — for configuration and scenario keys.
  static Error at_key(const std::string& file, const std::string& key, std::string reason);

  const std::string& where() const noexcept { return where_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string where_;
  std::string reason_;
};

// A usage problem found after parsing (e.g. two options that conflict): the CLIs exit 2
// (core/cli.hpp).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gd
