// The soak harness on a few dozen short episodes: the same seed gives the same report, every episode is
// accounted for per scene, and planted faults (walls read with flipped normals, Coulomb's law checked with
// mu = 0) are found in every episode they touch, each with a reproducer folder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "mcrsim/soak/soak.hpp"
#include "temp_folder.hpp"

namespace mcrsim::soak {
namespace {

namespace fs = std::filesystem;

SoakSettings short_run(const std::string& name, long episodes, double duration, const std::string& only, int vessels) {
  SoakSettings s;
  s.episodes = episodes;
  s.seed = 2027;
  s.jobs = 2;
  s.random_vessels = vessels;
  s.scenes = fs::path(MCRSIM_SOURCE_DIR) / "scenes";
  s.only = only;
  s.out = test::fresh_folder("soak/" + name);
  s.episode.duration = duration;
  return s;
}

// The report without wall times and without the folders (which differ between runs).
nlohmann::json comparable(const SoakReport& r) {
  nlohmann::json j = r.to_json(false);
  for (auto& f : j["failures"]) f.erase("reproducer");
  j["settings"].erase("scenes");
  return j;
}

TEST(SoakRun, SameSeedSameReportEveryEpisodeCounted) {
  const SoakReport a = run_soak(short_run("a", 24, 0.4, "planar,free,random", 1));
  const SoakReport b = run_soak(short_run("b", 24, 0.4, "planar,free,random", 1));
  EXPECT_EQ(comparable(a).dump(), comparable(b).dump());

  // Five shipped scenes (the planar ones, the coil-driven planar calibration among them, and the free instrument) and
  // one random vessel, every episode counted once under its scene.
  const nlohmann::json j = a.to_json();
  ASSERT_EQ(j["scenes"].size(), 6u);
  long total = 0;
  for (const auto& [name, scene] : j["per_scene"].items()) total += scene["episodes"].get<long>();
  EXPECT_EQ(total, 24);
  EXPECT_EQ(j["episodes"].size(), 24u);
  EXPECT_TRUE(j["per_scene"].contains("random_vessel_0"));
  // Episodes that finished ran every planned step; failed ones have a reproducer.
  for (const EpisodeResult& e : a.episodes) {
    if (e.failed()) {
      EXPECT_TRUE(fs::exists(e.reproducer / "scene.yaml")) << e.index;
      EXPECT_TRUE(fs::exists(e.reproducer / "inputs.csv")) << e.index;
    } else {
      EXPECT_NEAR(e.simulated_time, 0.4, 1e-9) << e.index << " " << e.scene;
      EXPECT_TRUE(e.reproducer.empty());
    }
  }
  EXPECT_TRUE(fs::exists(a.settings.out / "report.json"));
  EXPECT_FALSE(fs::exists(a.settings.out / "work"));
}

TEST(SoakRun, WallsWithFlippedNormalsMakeTheEscapeCheckFire) {
  SoakSettings s = short_run("flipped", 6, 0.1, "planar_calibration,planar_vasculature", 0);
  s.episode.injection = Injection::flipped_walls;
  const SoakReport r = run_soak(s);
  ASSERT_EQ(r.failed(), 6);
  for (const EpisodeResult& e : r.episodes) {
    ASSERT_FALSE(e.findings.empty());
    const auto escape =
        std::find_if(e.findings.begin(), e.findings.end(), [](const Finding& f) { return f.kind == "wall_escape"; });
    ASSERT_NE(escape, e.findings.end()) << e.index;
    EXPECT_EQ(escape->step, 0);  // already the initial state is behind the (flipped) walls
    EXPECT_TRUE(fs::exists(e.reproducer / "failure.json"));
    EXPECT_TRUE(fs::exists(e.reproducer / "replay.sh"));
  }
  EXPECT_EQ(r.to_json()["counts"]["wall_escape"], 6);
}

TEST(SoakRun, CoulombCheckedWithoutFrictionFiresOnEveryEpisodeWithFriction) {
  // The planar phantom is 4 mm high: random out-of-plane fields press the 1 mm tip onto its floor or lid.
  SoakSettings s = short_run("zero_friction", 8, 1.0, "planar_calibration", 0);
  s.episode.injection = Injection::zero_friction;
  const SoakReport r = run_soak(s);
  long with_contacts = 0;
  for (const EpisodeResult& e : r.episodes) {
    if (e.contact_records == 0) continue;
    ++with_contacts;
    const bool coulomb =
        std::any_of(e.findings.begin(), e.findings.end(), [](const Finding& f) { return f.kind == "coulomb"; });
    EXPECT_TRUE(coulomb) << "episode " << e.index << " had " << e.contact_records << " records";
  }
  EXPECT_GE(with_contacts, 4);
}

}  // namespace
}  // namespace mcrsim::soak
