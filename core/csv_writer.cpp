#include "core/csv_writer.hpp"

#include <charconv>
#include <cmath>

#include "core/error.hpp"

namespace gd {

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const Provenance& p,
                     std::vector<std::string> columns)
    : path_(path), out_(path_.partial()), columns_(std::move(columns)) {
  if (!out_) throw Error(path.string(), "cannot open for writing");
  out_ << "# tool: " << p.tool << " " << p.version << "\n"
       << "# command: " << p.command_line << "\n"
       << "# calibration: " << p.calibration.summary() << "\n";
  for (std::size_t i = 0; i < columns_.size(); ++i) out_ << (i ? "," : "") << columns_[i];
  out_ << "\n";
}

void CsvWriter::row(std::span<const double> values) {
  if (values.size() != columns_.size())
    throw Error(path_.final_path().string(), "row has " + std::to_string(values.size()) +
                                                 " values for " + std::to_string(columns_.size()) +
                                                 " columns");
  for (std::size_t i = 0; i < values.size(); ++i)
    out_ << (i ? "," : "") << format_number(values[i]);
  out_ << '\n';
}

void CsvWriter::commit() {
  out_.close();
  if (!out_) throw Error(path_.final_path().string(), "write failed");
  path_.commit();
}

}  // namespace gd
