// Reading the three tip trajectory formats, and the errors for malformed files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mcrsim/analysis/tip_series.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::analysis {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text) {
  try {
    parse_tip_series(text, "tip.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TipSeries, TrackedFormatKeepsAngle) {
  const TipSeries s = parse_tip_series("t,x,y,ang\n1.5,0.01,-0.02,0.25\n1.54,0.011,-0.021,0.5\n", "e.csv");
  EXPECT_EQ(s.format, TipSeriesFormat::tracked);
  ASSERT_EQ(s.size(), 2);
  EXPECT_EQ(s.samples(1, tip_column::time), 1.54);
  const PlanarTipPose pose = planar_pose(s.format, s.samples.row(0));
  EXPECT_EQ(pose.position, Eigen::Vector2d(0.01, -0.02));
  EXPECT_EQ(pose.angle, 0.25);
}

TEST(TipSeries, ColumnsAreFoundByNameInAnyOrder) {
  const TipSeries s = parse_tip_series("ang,y,x,t\n0.5,2,1,7\n", "e.csv");
  EXPECT_EQ(s.samples(0, tip_column::time), 7.0);
  EXPECT_EQ(s.samples(0, tip_column::x), 1.0);
  EXPECT_EQ(s.samples(0, tip_column::y), 2.0);
  EXPECT_EQ(s.samples(0, tip_column::tracked_angle), 0.5);
}

TEST(TipSeries, TopicDumpTimeIsNanoseconds) {
  const TipSeries s = parse_tip_series(
      "%time,field.position.x,field.position.y,field.position.z,field.orientation.x,field.orientation.y,"
      "field.orientation.z,field.orientation.w\r\n"
      "1645118571961531578,0.001,-0.035,0,0.5,0.5,0.5,0.5\r\n",
      "dump.csv");
  EXPECT_EQ(s.format, TipSeriesFormat::topic_dump);
  EXPECT_EQ(s.samples(0, tip_column::time), 1645118571961531578.0 * 1e-9);
  // q = (0.5, 0.5, 0.5, 0.5) maps the local x axis onto +y: angle 0 from +y.
  EXPECT_NEAR(planar_pose(s.format, s.samples.row(0)).angle, 0.0, 1e-15);
}

TEST(TipSeries, TipCsvDirectionIsLocalXOfTheNormalisedQuaternion) {
  // A rotation by theta about z takes local x to (cos theta, sin theta): angle from +y = pi/2 - theta.
  const double theta = 0.3;
  const double c = std::cos(theta / 2), s = std::sin(theta / 2);
  const std::string row = "0.1,0,0,0,0,0," + std::to_string(2 * s) + "," + std::to_string(2 * c) + "\n";
  const TipSeries series = parse_tip_series("t,x,y,z,qx,qy,qz,qw\n" + row, "tip.csv");
  EXPECT_EQ(series.format, TipSeriesFormat::mcrsim_tip);
  EXPECT_NEAR(planar_pose(series.format, series.samples.row(0)).angle, std::numbers::pi / 2 - theta, 1e-6);
}

TEST(TipSeries, QuaternionSignFlipsAreUndoneSoBinMeansKeepTheRotation) {
  // The second row is the same rotation with the opposite sign; after reading, the mean of the two
  // rows must still be that rotation (a raw mean would be the zero quaternion).
  const TipSeries s =
      parse_tip_series("t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0.6,0.8\n0.1,0,0,0,0,0,-0.6,-0.8\n", "tip.csv");
  const Eigen::RowVectorXd mean = 0.5 * (s.samples.row(0) + s.samples.row(1));
  EXPECT_EQ(mean(tip_column::qz), 0.6);
  EXPECT_EQ(mean(tip_column::qw), 0.8);
}

TEST(TipSeries, MalformedNumberNamesLineAndColumn) {
  const std::string message = error_of("t,x,y,ang\n0,0,0,0\n0.04,abc,0,0\n");
  EXPECT_THAT(message, HasSubstr("tip.csv"));
  EXPECT_THAT(message, HasSubstr("line 3, column 2 (x)"));
  EXPECT_THAT(message, HasSubstr("expected a finite number, got 'abc'"));
}

TEST(TipSeries, NonFiniteAndEmptyCellsAreRejected) {
  EXPECT_THAT(error_of("t,x,y,ang\n0,nan,0,0\n"), HasSubstr("line 2, column 2 (x)"));
  EXPECT_THAT(error_of("t,x,y,ang\n0,1,,0\n"), HasSubstr("line 2, column 3 (y)"));
}

TEST(TipSeries, WrongFieldCountNamesTheLine) {
  const std::string message = error_of("t,x,y,ang\n\n0,0,0\n");
  EXPECT_THAT(message, HasSubstr("line 3"));
  EXPECT_THAT(message, HasSubstr("expected 4 comma-separated values (3 found)"));
}

TEST(TipSeries, UnknownHeaderListsTheFormats) {
  const std::string message = error_of("time,px,py\n0,0,0\n");
  EXPECT_THAT(message, HasSubstr("line 1 (header)"));
  EXPECT_THAT(message, HasSubstr("t,x,y,ang"));
  EXPECT_THAT(message, HasSubstr("t,x,y,z,qx,qy,qz,qw"));
}

TEST(TipSeries, MissingColumnIsNamed) {
  EXPECT_THAT(error_of("t,x,y,z,qx,qy,qz\n0,0,0,0,0,0,0\n"), HasSubstr("expected a column 'qw'"));
}

TEST(TipSeries, ZeroQuaternionIsRejected) {
  EXPECT_THAT(error_of("t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,0\n"),
              HasSubstr("line 2: expected a non-zero orientation quaternion"));
}

TEST(TipSeries, MissingFileIsAnInputError) { EXPECT_THROW(read_tip_series("/nonexistent/tip.csv"), InputError); }

}  // namespace
}  // namespace mcrsim::analysis
