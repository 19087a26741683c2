// The files of `mcrsim field`: the actuation CSV reproduces the golden layout and values; bad CSV names line and
// column.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "../temp_folder.hpp"
#include "field_test_util.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/field/field_io.hpp"
#include "mcrsim/field/mpem.hpp"

namespace mcrsim {
namespace {

std::string temp_file(const std::string& name) {
  const auto dir = test::temp_file("field_io");
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(FieldIo, ActuationCsvHasTheGoldenLayoutAndValues) {
  const std::string cal_path = test::navion_file("Navion_2_Calibration_24-02-2020.yaml");
  const std::string golden_path = test::navion_file("mpem_golden_public.csv");
  if (!test::have_file(cal_path) || !test::have_file(golden_path)) {
    GTEST_SKIP() << "shared data missing: " << cal_path << " or " << golden_path;
  }
  const MpemCalibration cal = MpemCalibration::load(cal_path);
  const auto points = read_points_csv(golden_path);
  const std::string out = temp_file("actuation.csv");
  write_actuation_csv(cal, points, out);
  const NumericCsv ours = read_numeric_csv(out, {.allow_empty_cells = true});
  const NumericCsv golden = read_numeric_csv(golden_path, {.allow_empty_cells = true});
  ASSERT_EQ(ours.header.size(), 27u);
  for (std::size_t c = 0; c < ours.header.size(); ++c) EXPECT_EQ(ours.header[c], golden.header[c]);
  ASSERT_EQ(ours.rows(), golden.rows());
  for (Eigen::Index r = 0; r < ours.rows(); ++r) {
    for (Eigen::Index c = 0; c < 3; ++c) EXPECT_EQ(ours.values(r, c), golden.values(r, c));  // 17 digits round-trip
    double scale_A = 0, scale_G = 0;
    for (Eigen::Index c = 3; c < 12; ++c) scale_A = std::max(scale_A, std::abs(golden.values(r, c)));
    for (Eigen::Index c = 12; c < 27; ++c) scale_G = std::max(scale_G, std::abs(golden.values(r, c)));
    for (Eigen::Index c = 3; c < 27; ++c) {
      const double scale = c < 12 ? scale_A : scale_G;
      EXPECT_LE(std::abs(ours.values(r, c) - golden.values(r, c)), 1e-12 * scale + 1e-15)
          << ours.header[static_cast<std::size_t>(c)] << " row " << r;
    }
  }
}

TEST(FieldIo, BadCsvNamesFileLineAndColumn) {
  const std::string path = temp_file("bad.csv");
  std::ofstream(path) << "x,y,z\n0,0,0\n0.1,abc,0\n";
  try {
    read_points_csv(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), "line 3, column 2 (y)");
  }
  std::ofstream(path) << "x,y\n0,0\n";
  EXPECT_THROW(read_points_csv(path), InputError);  // no z column
  std::ofstream(path) << "x,y,z\n0,0\n";
  try {
    read_points_csv(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "line 2");
  }
}

}  // namespace
}  // namespace mcrsim
