#pragma once
// Randomised generated anatomies for soak episodes: tortuous vessels whose dimensions are drawn within the
// ranges docs/anatomy.md cites (ICA-like: 4-5 mm cervical tapering to 3.5-4 mm, with or without a saccular
// aneurysm of 6-25 mm; aorta-like: 20-25 mm tapering up to 25-30 mm, with one supra-aortic branch of 7-13 mm).
#include <string>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/soak/random_inputs.hpp"

namespace mcrsim::soak {

struct RandomVessel {
  anatomy::Anatomy anatomy;      // closed mesh with normals into the lumen, the centerlines, the entry pose
  std::string preset;            // the Table I instrument preset sized for it
  double insertion = 0.01;       // inserted length at t = 0, m
  double alarm_distance = 1e-3;  // m
  // N: the advancer stalls rather than push harder (a real advancer's limit; a displacement-controlled push of a
  // wire jammed by random inputs otherwise reaches tens of newtons).
  double max_advancer_force = 0.5;
  std::string description;  // one line: kind and the drawn dimensions
};

RandomVessel random_vessel(Random& random);

}  // namespace mcrsim::soak
