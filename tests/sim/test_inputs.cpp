// Inputs CSV: linear interpolation, the last row held, and exact errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../temp_folder.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/sim/inputs.hpp"

namespace mcrsim {
namespace {

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto path = test::temp_file(name);
  std::ofstream(path) << text;
  return path;
}

TEST(Inputs, InterpolatesLinearlyAndHoldsTheLastRow) {
  const auto path = write("mcrsim_inputs_ok.csv", "t,bx,by,bz,insertion_speed\n0,0,0,0,0\n1,0.02,0,0,0.01\n");
  const InputSchedule s = InputSchedule::load(path);
  EXPECT_NEAR(s.at(0.25).field.x(), 0.005, 1e-15);
  EXPECT_NEAR(s.at(0.25).insertion_speed, 0.0025, 1e-15);
  EXPECT_DOUBLE_EQ(s.at(5.0).field.x(), 0.02);
  EXPECT_FALSE(s.at(0.5).insertion.has_value());
  EXPECT_DOUBLE_EQ(s.end_time(), 1.0);
}

TEST(Inputs, BadFilesNameFileLineAndColumn) {
  auto message = [](const std::string& text) {
    try {
      InputSchedule::load(write("mcrsim_inputs_bad.csv", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("t,bx,by,bz\n0,0,abc,0\n").find("line 2"), std::string::npos);
  EXPECT_NE(message("t,bx,by\n0,0,0\n").find("bz"), std::string::npos);
  EXPECT_NE(message("t,bx,by,bz\n0,0,0,0\n0,0,0,0\n").find("increase"), std::string::npos);
  EXPECT_NE(message("t,bx,by,bz\n0,20,0,0\n").find("below 1 T"), std::string::npos);
  EXPECT_NE(message("t,bx,by,bz\n0,nan,0,0\n").find("mcrsim_inputs_bad.csv"), std::string::npos);
}

}  // namespace
}  // namespace mcrsim
