#include "mcrsim/field/csv_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "mcrsim/core/error.hpp"

namespace mcrsim {

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (auto& s : cells) {
    const auto first = s.find_first_not_of(" \t");
    const auto last = s.find_last_not_of(" \t");
    s = first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
  }
  return cells;
}

std::string where(int line, std::size_t column, const std::string& name) {
  return "line " + std::to_string(line) + ", column " + std::to_string(column + 1) + " (" + name + ")";
}
}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw InputError(file, "line 1", "expected a column named '" + name + "' in the header");
  return static_cast<std::size_t>(it - header.begin());
}

bool CsvTable::has_column(const std::string& name) const {
  return std::find(header.begin(), header.end(), name) != header.end();
}

double CsvTable::value(std::size_t row, std::size_t col) const {
  const double v = rows[row][col];
  if (std::isnan(v))
    throw InputError(file, where(lines[row], col, header[col]), "expected a number, got an empty cell");
  return v;
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the file (does it exist?)");
  CsvTable table;
  table.file = path;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (table.header.empty()) {
      table.header = split(line);
      for (std::size_t c = 0; c < table.header.size(); ++c) {
        if (table.header[c].empty()) throw InputError(path, where(number, c, "header"), "expected a column name");
      }
      continue;
    }
    const std::vector<std::string> cells = split(line);
    if (cells.size() != table.header.size()) {
      throw InputError(path, "line " + std::to_string(number),
                       "expected " + std::to_string(table.header.size()) + " cells like the header, got " +
                           std::to_string(cells.size()));
    }
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (cells[c].empty()) {
        row[c] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(cells[c], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cells[c].size() || !std::isfinite(v)) {
        throw InputError(path, where(number, c, table.header[c]), "expected a number, got '" + cells[c] + "'");
      }
      row[c] = v;
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(number);
  }
  if (table.header.empty()) throw InputError(path, "line 1", "expected a header row of column names");
  return table;
}

}  // namespace mcrsim
