#include "core/output_set.hpp"

#include <system_error>

#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_lock.hpp"
#include "core/output_manifest.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

bool inside(const fs::path& inner, const fs::path& outer) {
  auto o = outer.begin(), i = inner.begin();
  for (; o != outer.end(); ++o, ++i)
    if (i == inner.end() || *i != *o) return false;
  return true;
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

void OutputSet::check_against_inputs(const fs::path& output_in, OutputKind kind) const {
  const fs::path output = without_trailing_separator(output_in);
  const fs::path n = normalised_path(output);
  for (const auto& in : inputs_) {
    if (n == in) throw Error(output.string(), "is an input of this run; refusing to overwrite it");
    if (kind == OutputKind::Directory && (inside(in, n) || n == in.parent_path()))
      throw Error(output.string(), "holds an input of this run (" + in.filename().string() +
                                       "); refusing to use it as an output folder");
  }
}

void OutputSet::declare(const fs::path& output_in, OutputKind kind) {
  if (output_in.empty()) throw Error("output", "empty output path");
  const fs::path output = without_trailing_separator(output_in);
  const fs::path n = normalised_path(output);
  for (const auto& d : declared_)
    if (d == n) throw Error(output.string(), "is given twice as an output");
  check_against_inputs(output, kind);
  check_output_target(output, kind, tool_);
  declared_.push_back(n);
}

void OutputSet::claim(const fs::path& output_in, OutputKind kind) {
  const fs::path output = without_trailing_separator(output_in);
  const fs::path n = normalised_path(output);
  for (const auto& c : claimed_)
    if (c == n) throw Error(output.string(), "is given twice as an output");
  check_against_inputs(output, kind);
  check_output_target(output, kind, tool_);
  claimed_.push_back(n);
}

void OutputSet::commit() {
  commit_outputs(entries_, tool_);
  committed_ = true;
}

}  // namespace gd
