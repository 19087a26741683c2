#pragma once
// Output files of a run: tip.csv every step, shapes.csv every N steps, summary.json at the end; currents.csv every
// step for an eMNS with coils.
#include <filesystem>
#include <fstream>
#include <string>

#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {

class RunRecorder {
 public:
  // Creates `directory` and opens the files; an unwritable folder is an InputError.
  RunRecorder(const std::filesystem::path& directory, int shape_every);

  void record(const Simulation& sim);
  // Writes summary.json. `error` is empty for a run that finished.
  void finish(const Simulation& sim, double wall_time, const std::string& error);

  const std::filesystem::path& directory() const { return directory_; }

 private:
  void write_shape(const Simulation& sim);
  void start(const Simulation& sim);  // headers that depend on the simulation (its coils, its command columns)

  std::filesystem::path directory_;
  int shape_every_;
  std::ofstream tip_, shapes_, field_, advancer_, contacts_, currents_;
  bool started_ = false;
  bool gradient_columns_ = false, force_columns_ = false;
};

}  // namespace mcrsim
