#pragma once
// A Simulation's snapshot (simulation.hpp) as bytes (native doubles), for files and Python's pickle.
#include <string>
#include <string_view>

#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {

std::string to_bytes(const SimulationSnapshot& snapshot);
// Throws std::invalid_argument for bytes that are not a snapshot (wrong header, truncated, trailing data).
SimulationSnapshot snapshot_from_bytes(std::string_view bytes);

}  // namespace mcrsim
