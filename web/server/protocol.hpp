#pragma once
// The WebSocket protocol of `mcrsim serve`: JSON messages from the page to the server, parsed and checked
// before anything acts on them. A message that is not valid (too large, not JSON, an unknown type, a wrong
// type or a non-finite number) is refused with one message saying what was expected, and changes nothing.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace mcrsim::web {

inline constexpr std::size_t kMaxMessageBytes = 64 * 1024;
inline constexpr double kMaxField = 1.0;           // T, as the inputs file allows
inline constexpr double kMaxInsertionSpeed = 1.0;  // m/s, as the inputs file allows
inline constexpr double kMaxSpeedFactor = 100.0;   // simulated seconds per wall second (0: as fast as possible)

// {"type":"command","field":[bx,by,bz],"insertion_speed":v}: either key may be left out (kept as it was).
struct CommandMessage {
  std::optional<Eigen::Vector3d> field;   // desired field at the control point, T
  std::optional<double> insertion_speed;  // advancer speed, m/s
};
struct ResetMessage {};
struct PauseMessage {};
struct ResumeMessage {};
// {"type":"scenario","name":"aortic_arch_medium"}: one of the scenes of the scenes folder, by file stem.
struct ScenarioMessage {
  std::string name;
};
// {"type":"speed","factor":f}: simulated seconds per wall second; 0 runs as fast as the machine gives.
struct SpeedMessage {
  double factor = 1.0;
};
// {"type":"record","on":bool}: start (the run from its start) or stop writing the applied inputs.
struct RecordMessage {
  bool on = true;
};

using ClientMessage = std::variant<CommandMessage, ResetMessage, PauseMessage, ResumeMessage, ScenarioMessage,
                                   SpeedMessage, RecordMessage>;

// A parsed message, or the reason it was refused.
struct Parsed {
  std::optional<ClientMessage> message;
  std::string error;  // empty when `message` is set
};

Parsed parse_client_message(std::string_view text);

// {"type":"error","message":...} as sent to the client.
std::string error_message(const std::string& what);

}  // namespace mcrsim::web
