#pragma once
// The numeric CSV reader lives in core (mcrsim/core/numeric_csv.hpp); these names keep the readers that
// still spell it analysis::NumericCsv compiling.
#include "mcrsim/core/numeric_csv.hpp"

namespace mcrsim::analysis {

using mcrsim::NumericCsv;
using mcrsim::parse_numeric_csv;
using mcrsim::read_numeric_csv;
using mcrsim::read_text_file;

}  // namespace mcrsim::analysis
