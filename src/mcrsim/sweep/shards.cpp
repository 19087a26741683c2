#include "mcrsim/sweep/shards.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/sweep/sweep.hpp"

namespace mcrsim {

std::string shard_table_name(int shard, int shards) { return fmt::format("sweep-shard-{}-of-{}.csv", shard, shards); }

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::pair<int, int> parse_shard(const std::string& text) {
  static const std::regex form(R"(^\s*(\d{1,6})\s*/\s*(\d{1,6})\s*$)");
  std::smatch m;
  if (std::regex_match(text, m, form)) {
    const int k = std::stoi(m[1].str());
    const int n = std::stoi(m[2].str());
    if (k >= 1 && k <= n) return {k, n};
  }
  throw InputError("--shard", text, "expected K/N with 1 <= K <= N (e.g. --shard 2/8 for the second of eight shares)");
}

namespace {

struct ShardTable {
  std::filesystem::path file;
  int shard = 0;
  int shards = 0;
  std::string header;                       // without the design column
  std::map<std::size_t, std::string> rows;  // design index -> the row without it
  std::size_t folder_column = 0;
};

ShardTable read_shard_table(const std::filesystem::path& file, int shard, int shards) {
  ShardTable t{file, shard, shards, {}, {}, 0};
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "", "a readable shard table");
  std::string line;
  if (!std::getline(in, line) || line.rfind("design,", 0) != 0) {
    throw InputError(file.string(), "design",
                     "a header that starts with the column 'design' (a table of sweep --shard)");
  }
  t.header = line.substr(7);
  const std::vector<std::string> columns = split_csv_line(t.header);
  const auto folder = std::find(columns.begin(), columns.end(), "folder");
  if (folder == columns.end()) throw InputError(file.string(), "folder", "a column 'folder'");
  t.folder_column = static_cast<std::size_t>(folder - columns.begin());
  for (long number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::size_t comma = line.find(',');
    const std::string index = line.substr(0, comma);
    if (comma == std::string::npos || index.empty() || index.find_first_not_of("0123456789") != std::string::npos ||
        index.size() > 9) {
      throw InputError(file.string(), fmt::format("line {}", number),
                       "a design index (a whole number) in the first column");
    }
    const auto k = static_cast<std::size_t>(std::stoul(index));
    if (static_cast<int>(k % static_cast<std::size_t>(shards)) != shard - 1) {
      throw InputError(file.string(), fmt::format("line {}", number),
                       fmt::format("designs of shard {} of {} only (design {} belongs to shard {})", shard, shards, k,
                                   k % static_cast<std::size_t>(shards) + 1));
    }
    if (!t.rows.emplace(k, line.substr(comma + 1)).second) {
      throw InputError(file.string(), fmt::format("line {}", number), fmt::format("design {} once", k));
    }
  }
  return t;
}

void copy_into(const std::filesystem::path& from, const std::filesystem::path& to) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::equivalent(from, to, ec)) return;
  fs::create_directories(to.parent_path(), ec);
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
  if (ec) throw InputError(to.string(), "", "a writable output folder (" + ec.message() + ")");
}

}  // namespace

std::size_t merge_sweep_shards(const std::vector<std::filesystem::path>& folders, const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  static const std::regex name(R"(^sweep-shard-(\d{1,6})-of-(\d{1,6})\.csv$)");
  if (folders.empty()) throw InputError("sweep-merge", "DIR", "at least one folder with shard tables");
  // 1. The shard tables.
  std::vector<ShardTable> tables;
  std::map<int, fs::path> seen;
  int shards = 0;
  for (const fs::path& folder : folders) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) throw InputError(folder.string(), "", "a folder written by sweep --shard");
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(folder)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      std::smatch m;
      const std::string base = file.filename().string();
      if (!std::regex_match(base, m, name)) continue;
      const int k = std::stoi(m[1].str());
      const int n = std::stoi(m[2].str());
      if (shards == 0) shards = n;
      if (n != shards || k < 1 || k > n) {
        throw InputError(file.string(), "",
                         fmt::format("shard K of {} with 1 <= K <= {}, as the first table found", shards, shards));
      }
      if (const auto [it, inserted] = seen.emplace(k, file); !inserted) {
        throw InputError(file.string(), "", fmt::format("shard {} once (also in {})", k, it->second.string()));
      }
      tables.push_back(read_shard_table(file, k, n));
    }
  }
  if (tables.empty())
    throw InputError(folders.front().string(), "", "sweep-shard-K-of-N.csv tables (from sweep --shard K/N)");
  std::string missing;
  for (int k = 1; k <= shards; ++k) {
    if (seen.count(k) == 0) missing += fmt::format("{}{}", missing.empty() ? "" : ", ", k);
  }
  if (!missing.empty()) {
    throw InputError(folders.front().string(), "", fmt::format("all {} shards (missing: {})", shards, missing));
  }
  // 2. One sweep: the same columns, every design once from 0 on.
  std::map<std::size_t, std::pair<std::string, const ShardTable*>> rows;
  for (const ShardTable& t : tables) {
    if (t.header != tables.front().header) {
      throw InputError(t.file.string(), "header",
                       "the columns of " + tables.front().file.string() + " (the same sweep)");
    }
    for (const auto& [k, row] : t.rows) rows.emplace(k, std::make_pair(row, &t));
  }
  if (rows.empty()) throw InputError(tables.front().file.string(), "", "at least one design");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows.count(k) == 0) {
      throw InputError(tables.front().file.string(), "design",
                       fmt::format("designs 0 to {} (design {} is in no shard)", rows.rbegin()->first, k));
    }
  }
  // 3. The table one run writes, and the folders beside it.
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(out.string(), "--out", "a folder that can be created (" + ec.message() + ")");
  const fs::path table = out / "sweep.csv";
  const fs::path partial = out / "sweep.csv.partial";
  {
    std::ofstream file(partial, std::ios::binary);
    if (!file) throw InputError(partial.string(), "", "a writable output folder");
    file << tables.front().header << "\n";
    for (const auto& [k, entry] : rows) file << entry.first << "\n";
    if (!file) throw InputError(partial.string(), "", "a writable output folder (disk full?)");
  }
  for (const auto& [k, entry] : rows) {
    const std::vector<std::string> fields = split_csv_line(entry.first);
    const ShardTable& t = *entry.second;
    if (t.folder_column < fields.size() && !fields[t.folder_column].empty()) {
      const fs::path from = t.file.parent_path() / fields[t.folder_column];
      if (fs::exists(from)) copy_into(from, out / fields[t.folder_column]);
    }
  }
  for (const ShardTable& t : tables) {
    const fs::path anatomy = t.file.parent_path() / "anatomy_centerline.csv";
    if (fs::exists(anatomy)) copy_into(anatomy, out / "anatomy_centerline.csv");
  }
  fs::rename(partial, table);
  return rows.size();
}

}  // namespace mcrsim
