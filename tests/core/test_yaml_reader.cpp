// The checked YAML view every reader of user files goes through (core/yaml_reader): values, ranges, and errors
// that name the file, the full key path and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "error_message.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/yaml_reader.hpp"

namespace mcrsim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

using test::input_error_message;

TEST(YamlReader, ReadsNumbersVectorsPosesAndNestedMaps) {
  const YamlReader r = YamlReader::from_string(
      "a: 2.5\nv: [1, 2, 3]\nm: {n: 4, s: text}\npose: {position: [0.1, 0, 0], orientation: [0, 0, 1, 0]}\n",
      "scene.yaml");
  EXPECT_EQ(r.number("a"), 2.5);
  EXPECT_EQ(r.number("missing", 7.0), 7.0);
  EXPECT_EQ(r.vector3("v"), Eigen::Vector3d(1, 2, 3));
  const YamlReader m = r.map("m");
  EXPECT_EQ(m.integer("n", 0, 0, 10), 4);
  EXPECT_EQ(m.string("s"), "text");
  EXPECT_EQ(m.key_path("n"), "m.n");
  const Pose p = r.pose("pose");
  EXPECT_EQ(p.position, Eigen::Vector3d(0.1, 0, 0));
  // [qx, qy, qz, qw]: a half turn about z.
  EXPECT_EQ(p.orientation.coeffs(), Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_NO_THROW(m.finish());
  EXPECT_NO_THROW(r.finish());
}

TEST(YamlReader, ErrorsNameTheFileTheKeyPathAndWhatWasExpected) {
  const YamlReader r = YamlReader::from_string("outer: {inner: {d: -1, word: x, nan: .nan}}\n", "my.yaml");
  const YamlReader inner = r.map("outer").map("inner");
  EXPECT_THAT(input_error_message([&] {
                inner.number("d", Range{0.0, 1.0, "a diameter in metres, 0 .. 1"});
              }),
              AllOf(HasSubstr("my.yaml"), HasSubstr("outer.inner.d"), HasSubstr("a diameter in metres")));
  EXPECT_THAT(input_error_message([&] { inner.number("word"); }), AllOf(HasSubstr("outer.inner.word"), HasSubstr("x")));
  EXPECT_THAT(input_error_message([&] { inner.number("nan"); }), HasSubstr("outer.inner.nan"));
  EXPECT_THAT(input_error_message([&] { inner.number("absent"); }), HasSubstr("outer.inner.absent"));
  EXPECT_THAT(input_error_message([&] {
                inner.choice("word", {"a", "b"}, "a");
              }),
              AllOf(HasSubstr("a"), HasSubstr("b")));
}

TEST(YamlReader, UnknownKeysAreRejectedWithTheClosestKnownOne) {
  const YamlReader r = YamlReader::from_string("frction: 0.1\n", "s.yaml");
  EXPECT_EQ(r.number("friction", 0.0), 0.0);
  EXPECT_THAT(input_error_message([&] { r.finish(); }), AllOf(HasSubstr("frction"), HasSubstr("friction")));
  EXPECT_EQ(closest_match("frction", {"friction", "field"}), "friction");
  EXPECT_EQ(closest_match("zzzzzzzz", {"friction", "field"}), "");
}

TEST(YamlReader, MissingFilesAndBadSyntaxNameTheFile) {
  EXPECT_THAT(input_error_message([] { YamlReader::load_file("/nonexistent/scene.yaml"); }),
              HasSubstr("/nonexistent/scene.yaml"));
  EXPECT_THAT(input_error_message([] { YamlReader::from_string("a: [1, 2\n", "broken.yaml"); }),
              HasSubstr("broken.yaml"));
}

}  // namespace
}  // namespace mcrsim
