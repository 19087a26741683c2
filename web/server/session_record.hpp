#pragma once
// The record of one run of a training session: every step's applied inputs and tip pose, kept from the run's
// start so that recording can be switched on at any time, and written as
//   inputs_applied.csv  t,bx,by,bz,insertion_speed: one row per step at the step's end time, every number
//                       in its shortest round-trip form, so that `mcrsim run SCENE --inputs` evaluates each
//                       step's command exactly (its step end times fall on the rows, where the linear
//                       interpolation returns the row itself);
//   tip.csv             in the format of `mcrsim run`, to compare with the replay's tip.csv byte for byte;
//   session.json        the scene, the steps and the command line that replays the run.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mcrsim/sim/inputs.hpp"

namespace mcrsim::web {

class SessionRecord {
 public:
  // Rows kept in memory (about 100 bytes each): 87 minutes at 20 ms steps.
  static constexpr std::size_t kMaxRows = std::size_t{1} << 18;

  SessionRecord(std::filesystem::path scene_file, double time_step)
      : scene_file_(std::move(scene_file)), time_step_(time_step) {}
  ~SessionRecord() { stop(); }
  SessionRecord(const SessionRecord&) = delete;
  SessionRecord& operator=(const SessionRecord&) = delete;

  // The state at t = 0 (with the command the simulation starts with) and after every step.
  void add(double t, const InputSample& command, const Eigen::Vector3d& tip, const Eigen::Quaterniond& orientation);

  // Writes the run so far into `directory` and keeps writing; throws InputError when the folder cannot be
  // written or when the run is longer than the rows kept.
  void start(const std::filesystem::path& directory);
  void stop();
  void flush();
  bool recording() const { return file_inputs_.is_open(); }
  const std::filesystem::path& directory() const { return directory_; }
  long steps() const { return static_cast<long>(rows_) - 1; }

 private:
  struct Row {
    double t;
    Eigen::Vector3d field;
    double speed;
    Eigen::Vector3d tip;
    Eigen::Quaterniond orientation;
  };
  void write(const Row& r);
  void write_summary();

  std::filesystem::path scene_file_;
  double time_step_;
  std::vector<Row> history_;
  std::size_t rows_ = 0;
  bool truncated_ = false;
  double last_t_ = 0.0;
  std::filesystem::path directory_;
  std::ofstream file_inputs_, file_tip_;
};

}  // namespace mcrsim::web
