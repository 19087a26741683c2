// The Table I presets: the paper's instruments and numerics, and their use from a scene file.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/presets.hpp"
#include "mcrsim/scene/scene.hpp"

namespace mcrsim {
namespace {

struct Row {
  const char* name;
  double distal_mm, od_mm, id_mm, e_distal_mpa, e_proximal_mpa;
  int distal_nodes;
  double proximal_nodes_per_cm, dt, friction;
  int magnets;
  double magnet_length_mm;
};

// Table I, with the node counts, time steps and friction of Sections III-E, IV-A and IV-B.
const Row kTable[] = {
    {"validation", 110, 1.0, 0.8, 40, 600, 7, 1.15, 0.02, 0.01, 3, 4},
    {"aa_short", 14, 1.33, 0.8, 21, 170, 6, 0.6, 0.02, 0.02, 2, 4},
    {"aa_medium", 34, 1.33, 0.8, 21, 170, 6, 0.6, 0.02, 0.02, 2, 4},
    {"aa_long", 54, 1.33, 0.8, 21, 170, 6, 0.6, 0.02, 0.02, 2, 4},
    {"ica_short", 10, 0.7, 0.0, 500, 20000, 10, 1.5, 0.005, 0.3, 2, 1},
    {"ica_medium", 30, 0.7, 0.0, 500, 20000, 10, 1.5, 0.005, 0.3, 2, 1},
    {"ica_long", 40, 0.7, 0.0, 500, 20000, 10, 1.5, 0.005, 0.3, 2, 1},
};

TEST(Presets, MatchTableOne) {
  ASSERT_EQ(instrument_presets().size(), std::size(kTable));
  for (const Row& row : kTable) {
    SCOPED_TRACE(row.name);
    const InstrumentPreset& p = instrument_preset(row.name);
    ASSERT_EQ(p.segments.size(), 2u);
    const SegmentSpec& proximal = p.segments[0];
    const SegmentSpec& distal = p.segments[1];
    EXPECT_DOUBLE_EQ(distal.length, row.distal_mm * 1e-3);
    for (const SegmentSpec& s : p.segments) {
      EXPECT_DOUBLE_EQ(s.outer_diameter, row.od_mm * 1e-3);
      EXPECT_DOUBLE_EQ(s.inner_diameter, row.id_mm * 1e-3);
    }
    EXPECT_DOUBLE_EQ(distal.young_modulus, row.e_distal_mpa * 1e6);
    EXPECT_DOUBLE_EQ(proximal.young_modulus, row.e_proximal_mpa * 1e6);
    EXPECT_EQ(distal.elements, row.distal_nodes);
    EXPECT_NEAR(proximal.elements / (proximal.length * 100.0), row.proximal_nodes_per_cm,
                0.5 / (proximal.length * 100.0) + 1e-9);  // rounded to whole elements
    EXPECT_DOUBLE_EQ(p.time_step, row.dt);
    EXPECT_DOUBLE_EQ(p.friction, row.friction);
    ASSERT_EQ(static_cast<int>(p.magnets.size()), row.magnets);
    for (const MagnetSpec& m : p.magnets) {
      EXPECT_DOUBLE_EQ(m.length, row.magnet_length_mm * 1e-3);
      EXPECT_DOUBLE_EQ(m.remanence, 1.45);
      EXPECT_LE(m.at, distal.length + 1e-12);  // on the distal section or at its junction
    }
    EXPECT_DOUBLE_EQ(p.magnets.front().at, 0.0);  // a magnet at the tip
  }
  // Section IV: the second magnet of the two-magnet robots sits at the distal/proximal junction.
  EXPECT_DOUBLE_EQ(instrument_preset("aa_long").magnets[1].at, 0.054);
  EXPECT_DOUBLE_EQ(instrument_preset("ica_short").magnets[1].at, 0.010);
}

TEST(Presets, TipMagnetMomentFollowsFromItsVolume) {
  // AA magnets: 4 mm rings of the catheter's diameters, |m| = Br V / mu0.
  const MagnetSpec& m = instrument_preset("aa_medium").magnets[0];
  const double volume = std::numbers::pi / 4.0 * (1.33e-3 * 1.33e-3 - 0.8e-3 * 0.8e-3) * 4e-3;
  EXPECT_NEAR(magnet_moment(m), 1.45 * volume / (4e-7 * std::numbers::pi), 1e-9);
}

Scene from(const std::string& text) { return parse_scene(YamlReader::from_string(text, "preset.yaml"), "."); }

TEST(Presets, SceneTakesTheInstrumentAndNumericsAndMayOverrideThem) {
  const Scene s = from("instrument: {preset: ica_medium}\n");
  EXPECT_DOUBLE_EQ(s.time_step, 0.005);
  EXPECT_DOUBLE_EQ(s.contact.friction, 0.3);
  EXPECT_EQ(s.instrument.segments.size(), 2u);
  EXPECT_EQ(s.instrument.magnets.size(), 2u);
  const Scene o = from("time_step: 0.01\ncontact: {friction: 0.1}\ninstrument:\n  preset: aa_short\n  magnets: []\n");
  EXPECT_DOUBLE_EQ(o.time_step, 0.01);
  EXPECT_DOUBLE_EQ(o.contact.friction, 0.1);
  EXPECT_TRUE(o.instrument.magnets.empty());
  EXPECT_DOUBLE_EQ(o.instrument.segments[1].length, 0.014);
}

TEST(Presets, UnknownPresetListsTheChoices) {
  try {
    from("instrument: {preset: aa_medum}\n");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("instrument.preset"), std::string::npos) << what;
    EXPECT_NE(what.find("aa_medium"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace mcrsim
