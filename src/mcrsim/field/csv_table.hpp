#pragma once
// A numeric CSV table with a header row, as the field commands read and write them. Errors name the file, the line
// and the column.
#include <string>
#include <vector>

namespace mcrsim {

struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // empty cells are NaN
  std::vector<int> lines;                 // 1-based file line of each row

  // Index of a column; an InputError naming the file and the missing column when absent.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  // The value at (row, column), an InputError naming line and column when the cell is empty.
  double value(std::size_t row, std::size_t column) const;
};

// Reads `path`: a header of names, then rows of numbers with the header's cell count. Blank lines are skipped.
CsvTable read_csv(const std::string& path);

}  // namespace mcrsim
