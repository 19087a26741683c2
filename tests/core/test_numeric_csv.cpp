// The one numeric CSV reader (core/numeric_csv) that trajectories, inputs, shapes, field grids and
// calibration measurements go through: values, and errors that name the file, the line, the column and
// what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "error_message.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"

namespace mcrsim {
namespace {

using ::testing::HasSubstr;

using test::input_error_message;

TEST(NumericCsv, ReadsValuesLinesAndHeader) {
  const NumericCsv csv = parse_numeric_csv(" t , x\r\n\n0, +1.5\r\n  \n1e-3,-2\n", "a.csv");
  ASSERT_EQ(csv.header.size(), 2u);
  EXPECT_EQ(csv.header[0], "t");
  EXPECT_EQ(csv.header[1], "x");
  ASSERT_EQ(csv.rows(), 2);
  EXPECT_EQ(csv.values(0, 1), 1.5);
  EXPECT_EQ(csv.values(1, 0), 1e-3);
  EXPECT_EQ(csv.values(1, 1), -2.0);
  EXPECT_EQ(csv.lines, (std::vector<std::size_t>{3, 5}));
  EXPECT_EQ(csv.find("x"), 1);
  EXPECT_EQ(csv.find("y"), -1);
  EXPECT_TRUE(csv.has("t"));
  EXPECT_EQ(csv.require("t", "time, s"), 0);
  EXPECT_EQ(csv.at(1, 1), -2.0);
}

TEST(NumericCsv, ErrorsNameFileLineColumnAndExpectation) {
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("t,x\n0,abc\n", "a.csv"); }),
              HasSubstr("a.csv: line 2, column 2 (x): expected a finite number, got 'abc'"));
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("t,x\n0,nan\n", "a.csv"); }),
              HasSubstr("line 2, column 2 (x): expected a finite number, got 'nan'"));
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("t,x\n0,\n", "a.csv"); }),
              HasSubstr("line 2, column 2 (x): expected a finite number, got ''"));
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("t,x\n0,1,2\n", "a.csv"); }),
              HasSubstr("line 2: expected 2 comma-separated values (3 found)"));
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("t,,x\n", "a.csv"); }),
              HasSubstr("line 1, column 2: expected a column name in the header"));
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("\n\n", "a.csv"); }), HasSubstr("expected a header line"));
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("t,x\n0,1\n", "a.csv").require("y", "tip y, m"); }),
              HasSubstr("a.csv: line 1 (header): expected a column 'y' (tip y, m)"));
  EXPECT_THAT(input_error_message([] { read_numeric_csv("/nonexistent/mcrsim/file.csv"); }),
              HasSubstr("file.csv: expected a readable file"));
}

TEST(NumericCsv, EmptyCellsWhereAllowedAreCheckedOnUse) {
  const NumericCsv csv = parse_numeric_csv("x,y,bx\n1,2,\n3,4,5\n", "grid.csv", {.allow_empty_cells = true});
  ASSERT_EQ(csv.rows(), 2);
  EXPECT_TRUE(std::isnan(csv.values(0, 2)));
  EXPECT_EQ(csv.at(0, 1), 2.0);
  EXPECT_EQ(csv.at(1, 2), 5.0);
  EXPECT_THAT(input_error_message([&] { csv.at(0, 2); }),
              HasSubstr("grid.csv: line 2, column 3 (bx): expected a number, got an empty cell"));
  // A cell that is not a number is still an error at once.
  EXPECT_THAT(input_error_message([] { parse_numeric_csv("x\n1e\n", "g.csv", {.allow_empty_cells = true}); }),
              HasSubstr("line 2, column 1 (x): expected a finite number, got '1e'"));
}

}  // namespace
}  // namespace mcrsim
