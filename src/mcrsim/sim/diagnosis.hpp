#pragma once
// What a stopped simulation can tell about why: appended to the message of a run that stopped.
#include <string>

namespace mcrsim {

class Simulation;

// The causes the simulation can see in its current state, as sentences after a "; " (empty when none is seen):
// the field sampled outside the eMNS's calibrated workspace (how often), nodes behind the walls of the
// environment (how many, the deepest, where).
std::string stop_diagnosis(const Simulation& sim);

}  // namespace mcrsim
