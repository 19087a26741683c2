#include "protocol.hpp"

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>

namespace mcrsim::web {

namespace {

using nlohmann::json;

struct Refused {
  std::string what;
};

// Every key of `object` must be one of `allowed` (besides "type"): a misspelt key would otherwise be ignored.
void only_keys(const json& object, const std::string& type, std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : object.items()) {
    if (key == "type") continue;
    bool known = false;
    std::string list;
    for (const char* a : allowed) {
      known = known || key == a;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    if (!known) {
      throw Refused{type + ": unknown key \"" + key + "\"" +
                    (list.empty() ? std::string(" (the message takes no other key)") : " (expected " + list + ")")};
    }
  }
}

double finite_number(const json& value, const std::string& where, const std::string& expected) {
  if (!value.is_number()) throw Refused{where + ": expected " + expected};
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw Refused{where + ": expected a finite number, " + expected};
  return x;
}

// -0.0 becomes +0.0, so that a command written to an inputs file and read back is the same bits.
double positive_zero(double x) { return x + 0.0; }

CommandMessage parse_command(const json& j) {
  only_keys(j, "command", {"field", "insertion_speed"});
  CommandMessage c;
  if (j.contains("field")) {
    const json& f = j["field"];
    if (!f.is_array() || f.size() != 3)
      throw Refused{"command.field: expected an array of 3 numbers [bx, by, bz] in tesla"};
    Eigen::Vector3d b;
    for (int i = 0; i < 3; ++i) {
      b[i] = positive_zero(finite_number(f[static_cast<std::size_t>(i)], "command.field[" + std::to_string(i) + "]",
                                         "a field component in tesla"));
    }
    if (b.norm() > kMaxField) throw Refused{"command.field: expected a field below 1 T (SI units: 0.02 for 20 mT)"};
    c.field = b;
  }
  if (j.contains("insertion_speed")) {
    const double v = positive_zero(finite_number(j["insertion_speed"], "command.insertion_speed", "a speed in m/s"));
    if (std::abs(v) > kMaxInsertionSpeed) throw Refused{"command.insertion_speed: expected a speed in m/s, -1 .. 1"};
    c.insertion_speed = v;
  }
  return c;
}

ClientMessage parse_object(const json& j) {
  if (!j.is_object()) throw Refused{"expected a JSON object with a \"type\""};
  if (!j.contains("type") || !j["type"].is_string())
    throw Refused{"expected a string \"type\" (command, reset, pause, resume, scenario, speed, record)"};
  const std::string type = j["type"].get<std::string>();
  if (type == "command") return parse_command(j);
  if (type == "reset" || type == "pause" || type == "resume") {
    only_keys(j, type, {});
    if (type == "reset") return ResetMessage{};
    if (type == "pause") return PauseMessage{};
    return ResumeMessage{};
  }
  if (type == "scenario") {
    only_keys(j, type, {"name"});
    if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty()) {
      throw Refused{"scenario.name: expected the name of a shipped scene, e.g. \"aortic_arch_medium\""};
    }
    return ScenarioMessage{j["name"].get<std::string>()};
  }
  if (type == "speed") {
    only_keys(j, type, {"factor"});
    if (!j.contains("factor")) throw Refused{"speed.factor: expected a number (1: real time, 0: as fast as possible)"};
    const double f = finite_number(j["factor"], "speed.factor",
                                   "simulated seconds per wall second (1: real time, 0: as fast as possible)");
    if (f < 0.0 || f > kMaxSpeedFactor)
      throw Refused{"speed.factor: expected 0 (as fast as possible) or a factor in (0, 100]"};
    return SpeedMessage{f};
  }
  if (type == "record") {
    only_keys(j, type, {"on"});
    if (!j.contains("on") || !j["on"].is_boolean()) throw Refused{"record.on: expected true or false"};
    return RecordMessage{j["on"].get<bool>()};
  }
  throw Refused{"unknown message type \"" + type +
                "\" (expected command, reset, pause, resume, scenario, speed or record)"};
}

}  // namespace

Parsed parse_client_message(std::string_view text) {
  if (text.size() > kMaxMessageBytes) {
    return {std::nullopt, "message of " + std::to_string(text.size()) + " bytes refused: at most 65536 bytes"};
  }
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number beyond a double
    return {std::nullopt, std::string("not valid JSON: ") + e.what()};
  }
  try {
    return {parse_object(j), ""};
  } catch (const Refused& r) {
    return {std::nullopt, r.what};
  } catch (const json::exception& e) {
    return {std::nullopt, std::string("malformed message: ") + e.what()};
  }
}

std::string error_message(const std::string& what) {
  return json{{"type", "error"}, {"message", what}}.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace mcrsim::web
