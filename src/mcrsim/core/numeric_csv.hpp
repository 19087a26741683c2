#pragma once
// A CSV file of numbers under one header line: trajectories, inputs, shapes, field grids, calibration
// measurements. Every cell is a finite number (or, where a reader allows it, empty); an error names the
// file, the line, the column and what was expected.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mcrsim {

struct NumericCsvOptions {
  // Empty cells are read as NaN and checked when read through NumericCsv::at (tables with optional
  // columns per row); otherwise an empty cell is an error at once.
  bool allow_empty_cells = false;
};

struct NumericCsv {
  std::string source;               // file name, for messages
  std::vector<std::string> header;  // column names, trimmed
  Eigen::MatrixXd values;           // one row per data line, one column per header name
  std::vector<std::size_t> lines;   // 1-based file line of each row

  Eigen::Index rows() const { return values.rows(); }
  // Index of a column, or -1.
  Eigen::Index find(std::string_view name) const;
  bool has(std::string_view name) const { return find(name) >= 0; }
  // Index of a column that must exist; otherwise an InputError naming the header line and `what` the
  // column holds.
  Eigen::Index require(std::string_view name, std::string_view what) const;
  // The value of a cell; an InputError naming its line and column when it is empty.
  double at(Eigen::Index row, Eigen::Index column) const;
};

// Blank lines are skipped; "\r\n" line ends are accepted; numbers are read in the C locale (an optional
// leading '+').
NumericCsv parse_numeric_csv(std::string_view text, const std::string& source, const NumericCsvOptions& options = {});
NumericCsv read_numeric_csv(const std::filesystem::path& path, const NumericCsvOptions& options = {});

// The whole file as text; a file that cannot be opened is an InputError.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace mcrsim
