#pragma once
// Shards of a sweep for job arrays: each array task runs every N-th design (sweep --shard K/N) and writes
// its rows to sweep-shard-K-of-N.csv; `mcrsim sweep-merge` assembles them (sweep.hpp).
#include <string>
#include <vector>

namespace mcrsim {

// "sweep-shard-K-of-N.csv"
std::string shard_table_name(int shard, int shards);

// The fields of one CSV line as sweep.csv writes them (a field with a comma or a quote is quoted, quotes
// doubled).
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace mcrsim
