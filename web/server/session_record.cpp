#include "session_record.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "mcrsim/core/error.hpp"

namespace mcrsim::web {

void SessionRecord::add(double t, const InputSample& command, const Eigen::Vector3d& tip,
                        const Eigen::Quaterniond& orientation) {
  const Row row{t, command.field, command.insertion_speed, tip, orientation};
  ++rows_;
  last_t_ = t;
  if (history_.size() < kMaxRows) {
    history_.push_back(row);
  } else {
    truncated_ = true;
  }
  if (recording()) write(row);
}

void SessionRecord::write(const Row& r) {
  // Shortest round-trip decimal: reading it back gives the same double.
  file_inputs_ << fmt::format("{},{},{},{},{}\n", r.t, r.field.x(), r.field.y(), r.field.z(), r.speed);
  // The format of RunRecorder::record (mcrsim run's tip.csv).
  file_tip_ << fmt::format("{:.6f},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}\n", r.t, r.tip.x(),
                           r.tip.y(), r.tip.z(), r.orientation.x(), r.orientation.y(), r.orientation.z(),
                           r.orientation.w());
}

void SessionRecord::start(const std::filesystem::path& directory) {
  if (recording()) return;
  if (truncated_) {
    throw InputError(
        directory.string(), "record",
        "a run of at most " + std::to_string(kMaxRows - 1) + " steps to record from its start (reset, then record)");
  }
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw InputError(directory.string(), "--record", "a folder that can be created: " + ec.message());
  file_inputs_.open(directory / "inputs_applied.csv");
  file_tip_.open(directory / "tip.csv");
  if (!file_inputs_ || !file_tip_) {
    file_inputs_.close();
    file_tip_.close();
    throw InputError(directory.string(), "--record", "a writable folder");
  }
  directory_ = directory;
  file_inputs_ << "t,bx,by,bz,insertion_speed\n";
  file_tip_ << "t,x,y,z,qx,qy,qz,qw\n";
  for (const Row& r : history_) write(r);
  flush();
}

void SessionRecord::flush() {
  if (!recording()) return;
  file_inputs_.flush();
  file_tip_.flush();
  write_summary();
}

void SessionRecord::write_summary() {
  const long steps = this->steps();
  const std::string duration = fmt::format("{}", static_cast<double>(steps) * time_step_);
  const std::filesystem::path inputs = directory_ / "inputs_applied.csv";
  nlohmann::ordered_json j;
  j["scene"] = std::filesystem::absolute(scene_file_).string();
  j["steps"] = steps;
  j["time_step"] = time_step_;
  j["simulated_time"] = last_t_;
  j["replay"] = "mcrsim run " + j["scene"].get<std::string>() + " --inputs " +
                std::filesystem::absolute(inputs).string() + " --duration " + duration;
  std::ofstream out(directory_ / "session.json");
  out << j.dump(2) << "\n";
}

void SessionRecord::stop() {
  if (!recording()) return;
  flush();
  file_inputs_.close();
  file_tip_.close();
}

}  // namespace mcrsim::web
