#include "core/csv_reader.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

#include "core/error.hpp"

namespace gd {

namespace {

double parse_cell(const std::string& s, bool& ok) {
  ok = true;
  if (s == "nan" || s == "NaN" || s.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  ok = r.ec == std::errc() && r.ptr == s.data() + s.size();
  return v;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(path.string(), "no such file or not readable");
  CsvTable t;
  t.path_ = path;
  std::string line;
  long line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      t.comments_.push_back(line.size() > 2 && line[1] == ' ' ? line.substr(2) : line.substr(1));
      continue;
    }
    auto cells = split(line);
    if (!header) {
      t.columns_ = cells;
      t.data_.assign(cells.size(), {});
      header = true;
      continue;
    }
    if (cells.size() != t.columns_.size())
      throw Error(path.string(), "line " + std::to_string(line_no) + " has " +
                                     std::to_string(cells.size()) + " values for " +
                                     std::to_string(t.columns_.size()) +
                                     " columns (a half-written file?)");
    for (std::size_t c = 0; c < cells.size(); ++c) {
      bool ok = true;
      t.data_[c].push_back(parse_cell(cells[c], ok));
      if (!ok)
        throw Error(path.string(), "line " + std::to_string(line_no) + ": column " + t.columns_[c] +
                                       ": not a number: '" + cells[c] + "'");
    }
    ++t.rows_;
  }
  if (!header) throw Error(path.string(), "no header row (empty or half-written file)");
  return t;
}

bool CsvTable::has(const std::string& column) const {
  for (const auto& c : columns_)
    if (c == column) return true;
  return false;
}

const std::vector<double>& CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return data_[i];
  throw Error(path_.string(), "no column '" + name + "'");
}

std::string CsvTable::comment(const std::string& key) const {
  const std::string prefix = key + ": ";
  for (const auto& c : comments_)
    if (c.rfind(prefix, 0) == 0) return c.substr(prefix.size());
  return {};
}

}  // namespace gd
