#pragma once
// CSV output: `#` comment lines carry provenance and calibration (pandas: comment='#'), then one
// header row whose names end in their unit (x_px, u_mm_s, t_s), then the rows. Atomic.
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/number_text.hpp"
#include "core/provenance.hpp"

namespace gd {

class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const Provenance& provenance,
            std::vector<std::string> columns);
  void row(std::span<const double> values);
  void row(std::initializer_list<double> values) { row(std::span(values.begin(), values.size())); }
  void commit();
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  AtomicPath path_;
  CheckedFile out_;
  std::vector<std::string> columns_;
};

}  // namespace gd
