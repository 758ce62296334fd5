#include "sim/csv_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace sim {

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  auto flush = [&]() {
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? std::string()
                                               : cell.substr(first, last - first + 1));
    cell.clear();
  };
  for (char c : line) {
    if (c == ',') {
      flush();
    } else {
      cell.push_back(c);
    }
  }
  flush();
  return cells;
}

namespace {

double parseCell(const std::string& text, const std::string& where) {
  if (text.empty() || text == "nan" || text == "NaN" || text == "null") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE) {
    throw std::runtime_error(where + ": not a number: '" + text + "'");
  }
  return value;
}

}  // namespace

CsvTable CsvTable::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ": cannot open");
  }
  CsvTable table;
  table.path_ = path;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      continue;  // blank lines (a trailing newline pair) are not rows
    }
    auto cells = splitCsvLine(line);
    if (table.header_.empty()) {
      table.header_ = std::move(cells);
      continue;
    }
    const std::string where = path + ":" + std::to_string(line_no);
    if (cells.size() != table.header_.size()) {
      throw std::runtime_error(where + ": " + std::to_string(cells.size()) + " cells, header has " +
                               std::to_string(table.header_.size()));
    }
    std::vector<double> row;
    row.reserve(cells.size());
    for (const auto& cell : cells) {
      row.push_back(parseCell(cell, where));
    }
    table.rows_.push_back(std::move(row));
  }
  if (table.header_.empty()) {
    throw std::runtime_error(path + ": empty file (no header)");
  }
  return table;
}

bool CsvTable::hasColumn(const std::string& name) const {
  for (const auto& h : header_) {
    if (h == name) return true;
  }
  return false;
}

std::size_t CsvTable::columnIndex(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  std::string available;
  for (const auto& h : header_) {
    available += (available.empty() ? "" : ",") + h;
  }
  throw std::runtime_error(path_ + ": no column '" + name + "' (columns: " + available + ")");
}

std::vector<double> CsvTable::column(const std::string& name) const {
  const std::size_t idx = columnIndex(name);
  std::vector<double> out;
  out.reserve(rows_.size());
  for (const auto& row : rows_) {
    out.push_back(row[idx]);
  }
  return out;
}

}  // namespace sim
