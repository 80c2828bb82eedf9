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
#include "core/output_commit.hpp"

namespace gd {

class OutputSet final : public OutputCollector {
 public:
  explicit OutputSet(std::string tool);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  const std::string& tool() const override { return tool_; }
  // An input of the run (a file or a folder): no output may be it, and no folder output may
  // be or contain it.
  void add_input(const std::filesystem::path& input);
  // An output the run will write; checked now (check_output_target and the rules above).
  void declare(const std::filesystem::path& output, OutputKind kind);
  // Renames every handed-over output into place, or none (throws, leaving the old targets).
  void commit();
  std::size_t pending() const { return entries_.size(); }

  // AtomicPath's side (OutputCollector): its constructor claims, its commit() hands over.
  void claim(const std::filesystem::path& output, OutputKind kind) override;
  void adopt(PendingOutput e) override { entries_.push_back(std::move(e)); }

 private:
  void check_against_inputs(const std::filesystem::path& output, OutputKind kind) const;

  std::string tool_;
  std::vector<std::filesystem::path> inputs_;
  std::vector<std::filesystem::path> declared_, claimed_;
  std::vector<PendingOutput> entries_;
  bool committed_ = false;
};

}  // namespace gd
