#pragma once
// The one numeric CSV reader: trajectory.csv (sim/trajectory_csv.hpp), training logs,
// swarm_error.csv, eval tables.
// Columns are looked up by header name so callers do not depend on column order.
#include <string>
#include <vector>

namespace sim {

class CsvTable {
 public:
  // Reads a comma-separated file with one header line. Every cell must parse as a number;
  // an empty cell or "nan" reads as NaN. Throws std::runtime_error("FILE:LINE: reason").
  static CsvTable read(const std::string& path);

  const std::vector<std::string>& header() const { return header_; }
  std::size_t rowCount() const { return rows_.size(); }
  bool hasColumn(const std::string& name) const;
  // Index of `name`; throws std::runtime_error naming the file and the available columns.
  std::size_t columnIndex(const std::string& name) const;
  std::vector<double> column(const std::string& name) const;
  double at(std::size_t row, std::size_t col) const { return rows_[row][col]; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::vector<std::vector<double>> rows_;
};

// Splits one CSV line on commas and trims spaces / a trailing '\r' (files written on Windows).
std::vector<std::string> splitCsvLine(const std::string& line);

}  // namespace sim
