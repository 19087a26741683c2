#include "mcrsim/core/numeric_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "mcrsim/core/error.hpp"

namespace mcrsim {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string cell_key(std::size_t line, std::size_t column, std::string_view name) {
  std::string key = "line " + std::to_string(line) + ", column " + std::to_string(column);
  if (!name.empty()) key += " (" + std::string(name) + ")";
  return key;
}

}  // namespace

Eigen::Index NumericCsv::find(std::string_view name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<Eigen::Index>(i);
  }
  return -1;
}

Eigen::Index NumericCsv::require(std::string_view name, std::string_view what) const {
  const Eigen::Index index = find(name);
  if (index < 0) {
    throw InputError(source, "line 1 (header)",
                     "expected a column '" + std::string(name) + "' (" + std::string(what) + ")");
  }
  return index;
}

double NumericCsv::at(Eigen::Index row, Eigen::Index column) const {
  const double value = values(row, column);
  if (std::isnan(value)) {
    throw InputError(source,
                     cell_key(lines[static_cast<std::size_t>(row)], static_cast<std::size_t>(column) + 1,
                              header[static_cast<std::size_t>(column)]),
                     "expected a number, got an empty cell");
  }
  return value;
}

NumericCsv parse_numeric_csv(std::string_view text, const std::string& source, const NumericCsvOptions& options) {
  NumericCsv csv;
  csv.source = source;
  std::vector<double> cells;
  std::size_t line_number = 0;
  std::size_t position = 0;
  bool have_header = false;
  while (position <= text.size()) {
    const auto end = text.find('\n', position);
    const std::string_view line =
        text.substr(position, end == std::string_view::npos ? std::string_view::npos : end - position);
    position = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++line_number;
    if (trim(line).empty()) continue;
    const auto fields = split_fields(line);
    if (!have_header) {
      for (std::size_t c = 0; c < fields.size(); ++c) {
        if (fields[c].empty()) {
          throw InputError(source, cell_key(line_number, c + 1, ""), "expected a column name in the header");
        }
        csv.header.emplace_back(fields[c]);
      }
      have_header = true;
      continue;
    }
    if (fields.size() != csv.header.size()) {
      throw InputError(source, "line " + std::to_string(line_number),
                       "expected " + std::to_string(csv.header.size()) + " comma-separated values (" +
                           std::to_string(fields.size()) + " found)");
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::string_view field = fields[c];
      if (field.empty() && options.allow_empty_cells) {
        cells.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      double value = 0.0;
      const char* first = field.data();
      const char* last = field.data() + field.size();
      if (!field.empty() && *first == '+') ++first;
      const auto [ptr, ec] = std::from_chars(first, last, value);
      if (field.empty() || ec != std::errc() || ptr != last || !std::isfinite(value)) {
        throw InputError(source, cell_key(line_number, c + 1, csv.header[c]),
                         "expected a finite number, got '" + std::string(field) + "'");
      }
      cells.push_back(value);
    }
    csv.lines.push_back(line_number);
  }
  if (!have_header) throw InputError(source, "line 1", "expected a header line naming the columns");
  const auto rows = static_cast<Eigen::Index>(csv.lines.size());
  const auto cols = static_cast<Eigen::Index>(csv.header.size());
  csv.values.resize(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) csv.values(r, c) = cells[static_cast<std::size_t>(r * cols + c)];
  }
  return csv;
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "expected a readable file (does it exist?)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

NumericCsv read_numeric_csv(const std::filesystem::path& path, const NumericCsvOptions& options) {
  return parse_numeric_csv(read_text_file(path), path.string(), options);
}

}  // namespace mcrsim
