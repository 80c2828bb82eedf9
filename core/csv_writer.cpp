#include "core/csv_writer.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/output_set.hpp"

namespace gd {

CsvWriter::CsvWriter(const std::filesystem::path& path, const Provenance& p,
                     std::vector<std::string> columns)
    : path_(path, AtomicPath::Kind::File, false, p.outputs.get()),
      out_(path_.partial(), path_.final_path().string()),
      columns_(std::move(columns)) {
  std::string head = "# tool: " + p.tool + " " + p.version + "\n" + "# command: " + p.command_line +
                     "\n" + "# calibration: " + p.calibration.summary() + "\n";
  for (std::size_t i = 0; i < columns_.size(); ++i) head += (i ? "," : "") + columns_[i];
  out_.write(head + "\n");
}

void CsvWriter::row(std::span<const double> values) {
  if (values.size() != columns_.size())
    throw Error(path_.final_path().string(), "row has " + std::to_string(values.size()) +
                                                 " values for " + std::to_string(columns_.size()) +
                                                 " columns");
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line += ',';
    line += format_number(values[i]);
  }
  line += '\n';
  out_.write(line);
}

void CsvWriter::commit() {
  out_.close();
  path_.commit();
}

}  // namespace gd
