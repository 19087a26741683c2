#include "mcrsim/scene/presets.hpp"

#include <cmath>
#include <stdexcept>

namespace mcrsim {

namespace {

// Element count of a section discretised at `per_metre` nodes per metre (the paper's node densities).
int elements_at(double length, double per_metre) {
  return std::max(1, static_cast<int>(std::lround(length * per_metre)));
}

SegmentSpec segment(double length, double od, double id, double young, double density, int elements) {
  SegmentSpec s;
  s.length = length;
  s.outer_diameter = od;
  s.inner_diameter = id;
  s.young_modulus = young;
  s.poisson_ratio = 0.45;
  s.density = density;
  s.elements = elements;
  return s;
}

MagnetSpec magnet(double at, double length, double od, double id) {
  MagnetSpec m;
  m.at = at;
  m.length = length;
  m.outer_diameter = od;
  m.inner_diameter = id;
  m.remanence = 1.45;  // N52-grade NdFeB, as in the paper
  return m;
}

// Validation instrument (Table I, Section III-E): 110 mm distal (40 MPa) on a 600 MPa proximal tube,
// OD 1.0 / ID 0.8 mm; 7 distal nodes, 1.15 nodes/cm proximal, dt 20 ms, friction 0.01. Three 4 mm ring
// magnets (OD 1.33, ID 0.86 mm) along the distal section, at the tip and 35 and 70 mm back (Fig. 1).
InstrumentPreset validation() {
  InstrumentPreset p;
  p.name = "validation";
  p.description = "planar validation m-CR: 110 mm distal, OD 1.0 mm, E 40 / 600 MPa, 3 magnets";
  p.segments = {segment(0.5, 1.0e-3, 0.8e-3, 600e6, 1100.0, elements_at(0.5, 115.0)),
                segment(0.11, 1.0e-3, 0.8e-3, 40e6, 1100.0, 7)};
  for (double at : {0.0, 0.035, 0.07}) p.magnets.push_back(magnet(at, 4e-3, 1.33e-3, 0.86e-3));
  p.time_step = 0.02;
  p.friction = 0.01;
  return p;
}

// Aortic-arch angiography catheter (Table I AA, Section IV-A): OD 1.33 / ID 0.8 mm, E 21 MPa distal,
// 170 MPa proximal; 6 distal nodes, 0.6 nodes/cm proximal, dt 20 ms, friction 0.02. Two 4 mm magnets of
// the robot's diameters (Br 1.45 T): at the tip and at the distal/proximal junction. The proximal section is
// 0.6 m long, enough to reach the supra-aortic vessels from the femoral approach (about 0.35 m).
InstrumentPreset aortic_arch(const char* name, double distal) {
  InstrumentPreset p;
  p.name = name;
  p.description = "aortic-arch catheter: " + std::to_string(static_cast<int>(std::lround(distal * 1e3))) +
                  " mm distal, OD 1.33 mm, E 21 / 170 MPa, 2 magnets";
  constexpr double kProximal = 0.6;
  p.segments = {segment(kProximal, 1.33e-3, 0.8e-3, 170e6, 1100.0, elements_at(kProximal, 60.0)),
                segment(distal, 1.33e-3, 0.8e-3, 21e6, 1100.0, 6)};
  p.magnets = {magnet(0.0, 4e-3, 1.33e-3, 0.8e-3), magnet(distal, 4e-3, 1.33e-3, 0.8e-3)};
  p.time_step = 0.02;
  p.friction = 0.02;
  return p;
}

// Neurovascular guidewire (Table I ICA, Section IV-B): solid, OD 0.7 mm, E 500 MPa distal, 20 GPa proximal
// (a nitinol-like core, density 6450 kg/m^3); 10 distal nodes, 1.5 nodes/cm proximal, dt 5 ms, friction 0.3.
// Two 1 mm magnets at the tip and at the junction. The proximal section is 0.2 m long: the scene starts
// with the wire already in the cervical ICA.
InstrumentPreset carotid(const char* name, double distal) {
  InstrumentPreset p;
  p.name = name;
  p.description = "ICA guidewire: " + std::to_string(static_cast<int>(std::lround(distal * 1e3))) +
                  " mm distal, OD 0.7 mm solid, E 500 MPa / 20 GPa, 2 magnets";
  constexpr double kProximal = 0.2;
  p.segments = {segment(kProximal, 0.7e-3, 0.0, 20e9, 6450.0, elements_at(kProximal, 150.0)),
                segment(distal, 0.7e-3, 0.0, 500e6, 1100.0, 10)};
  p.magnets = {magnet(0.0, 1e-3, 0.7e-3, 0.0), magnet(distal, 1e-3, 0.7e-3, 0.0)};
  p.time_step = 0.005;
  p.friction = 0.3;
  return p;
}

}  // namespace

const std::vector<InstrumentPreset>& instrument_presets() {
  static const std::vector<InstrumentPreset> presets = {
      validation(),
      aortic_arch("aa_short", 0.014),
      aortic_arch("aa_medium", 0.034),
      aortic_arch("aa_long", 0.054),
      carotid("ica_short", 0.010),
      carotid("ica_medium", 0.030),
      carotid("ica_long", 0.040),
  };
  return presets;
}

std::vector<std::string> instrument_preset_names() {
  std::vector<std::string> names;
  for (const InstrumentPreset& p : instrument_presets()) names.push_back(p.name);
  return names;
}

const InstrumentPreset& instrument_preset(const std::string& name) {
  for (const InstrumentPreset& p : instrument_presets()) {
    if (p.name == name) return p;
  }
  throw std::out_of_range("no instrument preset " + name);
}

}  // namespace mcrsim
