#pragma once
// Reader for the CSV files CsvWriter writes: `#` comment lines (provenance, calibration), one
// header row, then numeric rows ("nan" for NaN). A row with the wrong number of values (a
// half-written file) is an error naming the file and the line.
#include <filesystem>
#include <string>
#include <vector>

namespace gd {

class CsvTable {
 public:
  static CsvTable read(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  const std::vector<std::string>& comments() const { return comments_; }  // without the "# "
  std::size_t rows() const { return rows_; }
  bool has(const std::string& column) const;
  // The whole column; gd::Error naming the file and the column when it is absent.
  const std::vector<double>& column(const std::string& name) const;
  // The text after "# key: " of the first comment line with that key ("" when absent).
  std::string comment(const std::string& key) const;

 private:
  std::filesystem::path path_;
  std::vector<std::string> columns_, comments_;
  std::vector<std::vector<double>> data_;  // per column
  std::size_t rows_ = 0;
};

}  // namespace gd
