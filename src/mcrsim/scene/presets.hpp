#pragma once
// The instruments of the paper's Table I with the numerics the paper ran them with (Sections III-E, IV-A,
// IV-B): node counts, time step and friction. A scene names one with `instrument.preset`.
#include <string>
#include <vector>

#include "mcrsim/rod/instrument.hpp"

namespace mcrsim {

struct InstrumentPreset {
  std::string name;                   // validation, aa_short, aa_medium, aa_long, ica_short, ica_medium, ica_long
  std::string description;            // one line for listings
  std::vector<SegmentSpec> segments;  // proximal -> distal
  std::vector<MagnetSpec> magnets;
  double time_step = 0.02;  // s
  double friction = 0.01;
};

// Every preset, in Table I order.
const std::vector<InstrumentPreset>& instrument_presets();
std::vector<std::string> instrument_preset_names();
// The preset of that name; std::out_of_range when there is none.
const InstrumentPreset& instrument_preset(const std::string& name);

}  // namespace mcrsim
