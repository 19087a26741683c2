#pragma once
// The soak harness: N randomised episodes over every shipped scene and over random vessels, run on all cores,
// each checked step by step (soak/episode.hpp); a reproducer folder for every failed episode, a summary and a
// JSON report.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mcrsim/soak/episode.hpp"

namespace mcrsim::soak {

struct SoakSettings {
  long episodes = 100;
  std::uint64_t seed = 1;
  int jobs = 0;            // 0: every hardware thread
  int random_vessels = 4;  // random vessels drawn for the run (each a scene slot beside the shipped ones)
  std::filesystem::path scenes = "scenes";  // shipped scenes: every *.yaml in this folder
  std::string only;  // keep only the slots whose name contains one of these, comma-separated (empty: all)
  std::filesystem::path out = "soak";
  EpisodeSettings episode;
};

struct SoakReport {
  SoakSettings settings;
  std::vector<SceneSlot> slots;
  std::vector<EpisodeResult> episodes;  // in episode order
  double wall_time = 0.0;               // s
  long failed() const;
  nlohmann::json to_json() const;  // without wall times when `timings` is false (for comparisons)
  nlohmann::json to_json(bool timings) const;
  std::string summary() const;  // counts per kind and per scene, the failed episodes' seeds
};

// Called after each episode with the episodes done and failed so far.
using SoakProgress = std::function<void(long done, long failed, long total, double wall_time)>;

// Prepares the slots (scenes read, task anatomies and random vessels generated, in parallel), runs the
// episodes on `jobs` threads, moves every failed episode's folder to OUT/reproducers/ and writes
// OUT/report.json and OUT/summary.txt. Bad settings or an unreadable scenes folder throw InputError.
SoakReport run_soak(const SoakSettings& settings, const SoakProgress& progress = {});

// The slots alone (for tests): shipped scenes of `settings.scenes` and `settings.random_vessels` random vessels.
std::vector<SceneSlot> prepare_slots(const SoakSettings& settings);

}  // namespace mcrsim::soak
