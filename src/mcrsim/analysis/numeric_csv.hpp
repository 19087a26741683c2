#pragma once
// A CSV file of numbers under one header line, as mcrsim writes and reads trajectories. Every cell must
// be a finite number; an error names the file, the line, the column and what was expected.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mcrsim::analysis {

struct NumericCsv {
  std::string source;               // file name, for messages
  std::vector<std::string> header;  // column names, trimmed
  Eigen::MatrixXd values;           // one row per data line, one column per header name
  std::vector<std::size_t> lines;   // 1-based file line of each row

  // Index of a column, or -1.
  Eigen::Index find(std::string_view name) const;
  // Index of a column that must exist; otherwise an InputError naming the header line.
  Eigen::Index require(std::string_view name, std::string_view what) const;
};

// Blank lines are skipped; "\r\n" line ends are accepted.
NumericCsv parse_numeric_csv(std::string_view text, const std::string& source);
NumericCsv read_numeric_csv(const std::filesystem::path& path);

// The whole file as text; a file that cannot be opened is an InputError.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace mcrsim::analysis
