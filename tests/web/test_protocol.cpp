// The client messages of `mcrsim serve`: every type parsed, and every kind of bad message refused with a
// message that says what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "protocol.hpp"

namespace mcrsim::web {
namespace {

template <class T>
const T& as(const Parsed& p) {
  EXPECT_TRUE(p.message.has_value()) << p.error;
  return std::get<T>(*p.message);
}

TEST(Protocol, CommandWithBothKeys) {
  const Parsed p = parse_client_message(R"({"type":"command","field":[0.01,-0.02,0.003],"insertion_speed":0.015})");
  const auto& c = as<CommandMessage>(p);
  ASSERT_TRUE(c.field && c.insertion_speed);
  EXPECT_EQ(*c.field, Eigen::Vector3d(0.01, -0.02, 0.003));
  EXPECT_EQ(*c.insertion_speed, 0.015);
}

TEST(Protocol, CommandKeysMayBeLeftOut) {
  const CommandMessage speed_only =
      as<CommandMessage>(parse_client_message(R"({"type":"command","insertion_speed":-0.01})"));
  EXPECT_FALSE(speed_only.field);
  EXPECT_EQ(*speed_only.insertion_speed, -0.01);
  const CommandMessage field_only =
      as<CommandMessage>(parse_client_message(R"({"type":"command","field":[0,0,0.02]})"));
  EXPECT_FALSE(field_only.insertion_speed);
  EXPECT_EQ(*field_only.field, Eigen::Vector3d(0, 0, 0.02));
}

TEST(Protocol, NegativeZeroBecomesPositiveZero) {
  // An inputs file written from the command and read back must give the same bits.
  const CommandMessage c =
      as<CommandMessage>(parse_client_message(R"({"type":"command","field":[-0.0,0.01,-0.0],"insertion_speed":-0.0})"));
  EXPECT_FALSE(std::signbit(c.field->x()));
  EXPECT_FALSE(std::signbit(c.field->z()));
  EXPECT_FALSE(std::signbit(*c.insertion_speed));
}

TEST(Protocol, OtherTypes) {
  EXPECT_TRUE(std::holds_alternative<ResetMessage>(*parse_client_message(R"({"type":"reset"})").message));
  EXPECT_TRUE(std::holds_alternative<PauseMessage>(*parse_client_message(R"({"type":"pause"})").message));
  EXPECT_TRUE(std::holds_alternative<ResumeMessage>(*parse_client_message(R"({"type":"resume"})").message));
  EXPECT_EQ(as<ScenarioMessage>(parse_client_message(R"({"type":"scenario","name":"aortic_arch_medium"})")).name,
            "aortic_arch_medium");
  EXPECT_EQ(as<SpeedMessage>(parse_client_message(R"({"type":"speed","factor":0})")).factor, 0.0);
  EXPECT_EQ(as<SpeedMessage>(parse_client_message(R"({"type":"speed","factor":2.5})")).factor, 2.5);
  EXPECT_FALSE(as<RecordMessage>(parse_client_message(R"({"type":"record","on":false})")).on);
}

// The refusal of `text` mentions `expected`.
void expect_refused(const std::string& text, const std::string& expected) {
  const Parsed p = parse_client_message(text);
  EXPECT_FALSE(p.message.has_value()) << text;
  EXPECT_NE(p.error.find(expected), std::string::npos) << text << " -> " << p.error;
}

TEST(Protocol, BadMessagesAreRefused) {
  expect_refused("{{", "not valid JSON");
  expect_refused("", "not valid JSON");
  expect_refused("\xff\xfe", "not valid JSON");
  expect_refused("[1,2]", "JSON object");
  expect_refused(R"({"field":[0,0,0]})", "string \"type\"");
  expect_refused(R"({"type":7})", "string \"type\"");
  expect_refused(R"({"type":"teleport"})", "unknown message type \"teleport\"");
  expect_refused(R"({"type":"command","field":[0,0]})", "array of 3 numbers");
  expect_refused(R"({"type":"command","field":"north"})", "array of 3 numbers");
  expect_refused(R"({"type":"command","field":[0,"a",0]})", "command.field[1]");
  expect_refused(R"({"type":"command","field":[0,0,1e999]})", "");  // overflow: refused by the parser or as non-finite
  expect_refused(R"({"type":"command","field":[0,0,1.5]})", "below 1 T");
  expect_refused(R"({"type":"command","insertion_speed":"fast"})", "command.insertion_speed");
  expect_refused(R"({"type":"command","insertion_speed":2})", "-1 .. 1");
  expect_refused(R"({"type":"command","feild":[0,0,0.02]})", "unknown key \"feild\"");
  expect_refused(R"({"type":"reset","now":true})", "unknown key \"now\"");
  expect_refused(R"({"type":"scenario"})", "scenario.name");
  expect_refused(R"({"type":"scenario","name":""})", "scenario.name");
  expect_refused(R"({"type":"speed","factor":-1})", "speed.factor");
  expect_refused(R"({"type":"speed","factor":1000})", "speed.factor");
  expect_refused(R"({"type":"record","on":"yes"})", "record.on");
}

TEST(Protocol, NonFiniteNumbersAreRefused) {
  // JSON has no NaN or infinity; a number too large for a double is one.
  for (const char* text : {R"({"type":"command","insertion_speed":1e400})", R"({"type":"speed","factor":-1e400})",
                           R"({"type":"command","field":[NaN,0,0]})"}) {
    EXPECT_FALSE(parse_client_message(text).message.has_value()) << text;
  }
}

TEST(Protocol, OversizedMessagesAreRefusedUnparsed) {
  std::string text = R"({"type":"reset","pad":")" + std::string(kMaxMessageBytes, 'x') + "\"}";
  expect_refused(text, "at most 65536 bytes");
  // Just at the limit a message is parsed (here: refused for its unknown key, not for its size).
  text = R"({"type":"reset","pad":")";
  text += std::string(kMaxMessageBytes - text.size() - 2, 'x') + "\"}";
  ASSERT_EQ(text.size(), kMaxMessageBytes);
  expect_refused(text, "unknown key \"pad\"");
}

TEST(Protocol, ErrorMessageIsJson) {
  const auto j = nlohmann::json::parse(error_message("bad \"thing\"\n\xff"));
  EXPECT_EQ(j["type"], "error");
  EXPECT_EQ(j["message"].get<std::string>().substr(0, 11), "bad \"thing\"");
}

}  // namespace
}  // namespace mcrsim::web
