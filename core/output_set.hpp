#pragma once
// The outputs of one run, committed all or none (docs/architecture.md, Safety of your data).
// A tool declares its inputs and outputs before it starts working, so two outputs with one
// path, an output that is an input, or a target that may not be replaced stop the run before
// any work. Each writer's AtomicPath enlisted here hands its finished partial over on commit();
// OutputSet::commit() then moves every earlier target aside, renames every partial into place,
// and only when all renames succeeded removes the old targets; on a failure it puts everything
// back as it was. A set destroyed without commit() removes the partials it holds.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/atomic_path.hpp"

namespace gd {

class OutputSet {
 public:
  explicit OutputSet(std::string tool);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  const std::string& tool() const { return tool_; }
  // An input of the run (a file or a folder): no output may be it, and no folder output may
  // be or contain it.
  void add_input(const std::filesystem::path& input);
  // An output the run will write; checked now (check_output_target and the rules above).
  void declare(const std::filesystem::path& output, AtomicPath::Kind kind);
  // Renames every handed-over output into place, or none (throws, leaving the old targets).
  void commit();
  std::size_t pending() const { return entries_.size(); }

  // One finished output waiting for commit(), with the lock on its target.
  struct Entry {
    std::filesystem::path partial, final_path;
    AtomicPath::Kind kind;
    std::shared_ptr<OutputLock> lock;
  };
  // Renames `entries` into place all or none (also used by a lone AtomicPath).
  static void commit_entries(std::vector<Entry>& entries, const std::string& tool);

 private:
  friend class AtomicPath;
  // AtomicPath's constructor: the same checks as declare(); a path may be claimed once.
  void claim(const std::filesystem::path& output, AtomicPath::Kind kind);
  void adopt(Entry e) { entries_.push_back(std::move(e)); }
  void check_against_inputs(const std::filesystem::path& output, AtomicPath::Kind kind) const;

  std::string tool_;
  std::vector<std::filesystem::path> inputs_;
  std::vector<std::filesystem::path> declared_, claimed_;
  std::vector<Entry> entries_;
  bool committed_ = false;
};

// Normalised absolute form used to compare paths that may not exist yet.
std::filesystem::path normalised_path(const std::filesystem::path& p);
// "out/" -> "out" (the folder a trailing separator names).
std::filesystem::path without_trailing_separator(const std::filesystem::path& p);

}  // namespace gd
