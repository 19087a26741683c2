#include "mcrsim/soak/soak.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "mcrsim/anatomy/mesh_export.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/parallel_for.hpp"
#include "mcrsim/scene/environment.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/soak/random_vessel.hpp"

namespace mcrsim::soak {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string>& failure_kinds() {
  static const std::vector<std::string> kinds{"input_error", "simulation_error", "exception", "non_finite",
                                              "hang",        "wall_escape",      "coulomb",   "complementarity"};
  return kinds;
}

int thread_count(int jobs) {
  if (jobs > 0) return jobs;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// body(0 .. count-1) on `jobs` threads (0: every core) through the project's one parallel loop.
void for_each_episode(long count, int jobs, const std::function<void(long)>& body) {
  parallel_for(static_cast<std::size_t>(count), thread_count(jobs), [&](std::size_t i) { body(static_cast<long>(i)); });
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw InputError(path.string(), "", "a writable file");
}

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// A shipped scene's text for an episode: without its inputs (the episode brings its own), every file it names
// made absolute so that the scene reads the same from the episode's folder.
std::string episode_yaml(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError(file.string(), "", std::string("a YAML scene file (") + e.what() + ")");
  }
  const fs::path dir = fs::absolute(file).parent_path();
  const auto absolute = [&](YAML::Node node, const char* key) {
    if (node.IsMap() && node[key] && node[key].IsScalar()) {
      const fs::path p = node[key].as<std::string>();
      if (p.is_relative()) node[key] = (dir / p).lexically_normal().string();
    }
  };
  root.remove("inputs");
  if (root["environment"] && root["environment"].IsSequence()) {
    for (YAML::Node env : root["environment"]) absolute(env, "mesh");
  }
  if (root["emns"]) absolute(root["emns"], "calibration");
  YAML::Emitter out;
  out << root;
  return std::string("# ") + file.filename().string() + " with the inputs of a soak episode\n" + out.c_str() + "\n";
}

std::string vessel_yaml(const std::string& name, const RandomVessel& v) {
  const Pose& e = v.anatomy.entry;
  const Eigen::Quaterniond& q = e.orientation;
  std::ostringstream s;
  s << "# " << v.description << "\n"
    << "name: " << name << "\n"
    << "emns: {type: uniform, field: [0, 0, 0]}\n"
    << "contact: {alarm_distance: " << number(v.alarm_distance) << "}\n"
    << "instrument:\n"
    << "  preset: " << v.preset << "\n"
    << "  base: {position: [" << number(e.position.x()) << ", " << number(e.position.y()) << ", "
    << number(e.position.z()) << "], orientation: [" << number(q.x()) << ", " << number(q.y()) << ", " << number(q.z())
    << ", " << number(q.w()) << "]}\n"
    << "  insertion: " << number(v.insertion) << "\n"
    << "  advancer: {max_force: " << number(v.max_advancer_force) << "}\n"
    << "environment:\n"
    << "  - {mesh: " << name << ".stl}\n";
  return s.str();
}

// Whether `name` contains one of the comma-separated parts of `only` (an empty `only` keeps every name).
bool selected(const std::string& only, const std::string& name) {
  if (only.empty()) return true;
  std::stringstream parts(only);
  std::string part;
  while (std::getline(parts, part, ',')) {
    if (!part.empty() && name.find(part) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

std::vector<SceneSlot> prepare_slots(const SoakSettings& settings) {
  std::vector<SceneSlot> slots;
  std::error_code error;
  if (!fs::is_directory(settings.scenes, error)) {
    throw InputError("--scenes", settings.scenes.string(), "a folder of scene files (*.yaml)");
  }
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(settings.scenes)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    if (!selected(settings.only, f.stem().string())) continue;
    SceneSlot slot;
    slot.name = f.stem().string();
    slot.description = "shipped scene " + f.filename().string();
    slot.yaml = episode_yaml(f);
    slots.push_back(std::move(slot));
  }
  const fs::path dir = settings.out / "scenes";
  fs::create_directories(dir);

  // Random vessels, each from its own seed.
  std::vector<SceneSlot> vessels(static_cast<std::size_t>(std::max(settings.random_vessels, 0)));
  for_each_episode(static_cast<long>(vessels.size()), settings.jobs, [&](long k) {
    Random random(episode_seed(settings.seed, -1 - k));
    const RandomVessel v = random_vessel(random);
    SceneSlot& slot = vessels[static_cast<std::size_t>(k)];
    slot.name = "random_vessel_" + std::to_string(k);
    slot.description = v.description + ", " + v.preset;
    slot.mesh_file = dir / (slot.name + ".stl");
    anatomy::export_mesh(v.anatomy.mesh, slot.mesh_file, anatomy::MeshFormat::stl);
    slot.yaml = vessel_yaml(slot.name, v);
  });
  for (SceneSlot& v : vessels) {
    if (selected(settings.only, v.name)) slots.push_back(std::move(v));
  }

  // The scenes as they read, their task anatomies (each generated once) and their walls.
  std::vector<Scene> scenes;
  for (const SceneSlot& slot : slots) {
    write_text(dir / (slot.name + ".yaml"), slot.yaml);
    scenes.push_back(load_scene(dir / (slot.name + ".yaml")));
  }
  std::vector<std::string> names;
  for (const Scene& s : scenes) {
    if (!s.anatomy.empty() && std::find(names.begin(), names.end(), s.anatomy) == names.end())
      names.push_back(s.anatomy);
  }
  std::vector<std::shared_ptr<const anatomy::Anatomy>> generated(names.size());
  for_each_episode(static_cast<long>(names.size()), settings.jobs, [&](long i) {
    generated[static_cast<std::size_t>(i)] =
        std::make_shared<const anatomy::Anatomy>(anatomy::generate(names[static_cast<std::size_t>(i)]));
  });
  for_each_episode(static_cast<long>(slots.size()), settings.jobs, [&](long i) {
    SceneSlot& slot = slots[static_cast<std::size_t>(i)];
    const Scene& scene = scenes[static_cast<std::size_t>(i)];
    if (!scene.anatomy.empty()) {
      const auto at = std::find(names.begin(), names.end(), scene.anatomy) - names.begin();
      slot.anatomy = generated[static_cast<std::size_t>(at)];
    }
    if (scene.environment.empty()) return;
    TriangleMesh walls = environment_mesh(scene, slot.anatomy.get());
    if (settings.episode.injection == Injection::flipped_walls) {
      for (Eigen::Vector3i& t : walls.triangles) std::swap(t[1], t[2]);
    }
    slot.walls = std::make_shared<const CollisionMesh>(std::move(walls));
  });
  return slots;
}

SoakReport run_soak(const SoakSettings& settings, const SoakProgress& progress) {
  if (settings.episodes < 0) throw InputError("--episodes", std::to_string(settings.episodes), "a count of 0 or more");
  const auto start = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  SoakReport report;
  report.settings = settings;
  fs::create_directories(settings.out);
  fs::remove_all(settings.out / "reproducers");
  fs::remove_all(settings.out / "work");
  report.slots = prepare_slots(settings);
  if (report.slots.empty()) {
    throw InputError("--scenes", settings.scenes.string(),
                     "at least one scene (or --random-vessels > 0) matching --only");
  }

  report.episodes.resize(static_cast<std::size_t>(settings.episodes));
  std::mutex mutex;
  long done = 0, failed = 0;
  for_each_episode(settings.episodes, settings.jobs, [&](long i) {
    const std::uint64_t seed = episode_seed(settings.seed, i);
    const SceneSlot& slot = report.slots[Random(seed).next() % report.slots.size()];
    const fs::path folder = settings.out / "work" / std::to_string(i);
    EpisodeResult result = run_episode(slot, i, seed, settings.episode, folder);
    if (result.failed()) {
      result.reproducer = settings.out / "reproducers" / (std::to_string(i) + "-" + slot.name);
      fs::create_directories(result.reproducer.parent_path());
      fs::rename(folder, result.reproducer);
      nlohmann::json failure = {
          {"episode", i}, {"seed", seed}, {"scene", slot.name}, {"command", replay_command(result.duration)}};
      for (const Finding& f : result.findings) {
        failure["findings"].push_back(
            {{"kind", f.kind}, {"time", f.time}, {"step", f.step}, {"message", f.message}, {"count", f.count}});
      }
      write_text(result.reproducer / "failure.json", failure.dump(2) + "\n");
    } else {
      fs::remove_all(folder);
    }
    const std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (result.failed()) ++failed;
    report.episodes[static_cast<std::size_t>(i)] = std::move(result);
    if (progress) progress(done, failed, settings.episodes, wall());
  });
  fs::remove_all(settings.out / "work");
  report.wall_time = wall();
  write_text(settings.out / "report.json", report.to_json().dump(2) + "\n");
  write_text(settings.out / "summary.txt", report.summary());
  return report;
}

long SoakReport::failed() const {
  return static_cast<long>(
      std::count_if(episodes.begin(), episodes.end(), [](const EpisodeResult& e) { return e.failed(); }));
}

nlohmann::json SoakReport::to_json() const { return to_json(true); }

nlohmann::json SoakReport::to_json(bool timings) const {
  nlohmann::json j;
  const char* injection = settings.episode.injection == Injection::flipped_walls   ? "flipped_walls"
                          : settings.episode.injection == Injection::zero_friction ? "zero_friction"
                                                                                   : "none";
  j["settings"] = {{"episodes", settings.episodes},
                   {"seed", settings.seed},
                   {"duration", settings.episode.duration},
                   {"budget", settings.episode.budget},
                   {"random_vessels", settings.random_vessels},
                   {"scenes", settings.scenes.string()},
                   {"only", settings.only},
                   {"injection", injection}};
  if (timings) {
    j["settings"]["jobs"] = thread_count(settings.jobs);
    j["wall_time"] = wall_time;
  }
  j["failed"] = failed();
  for (const SceneSlot& s : slots) j["scenes"].push_back({{"name", s.name}, {"description", s.description}});
  nlohmann::json counts = nlohmann::json::object();
  for (const std::string& k : failure_kinds()) counts[k] = 0;
  nlohmann::json per_scene = nlohmann::json::object();
  for (const SceneSlot& s : slots) {
    per_scene[s.name] = {
        {"episodes", 0}, {"failed", 0}, {"steps", 0}, {"simulated_time", 0.0}, {"kinds", nlohmann::json::object()}};
  }
  nlohmann::json failures = nlohmann::json::array();
  nlohmann::json list = nlohmann::json::array();
  for (const EpisodeResult& e : episodes) {
    nlohmann::json& scene = per_scene[e.scene];
    scene["episodes"] = scene["episodes"].get<long>() + 1;
    scene["steps"] = scene["steps"].get<long>() + e.steps;
    scene["simulated_time"] = scene["simulated_time"].get<double>() + e.simulated_time;
    nlohmann::json entry = {{"episode", e.index},
                            {"seed", e.seed},
                            {"scene", e.scene},
                            {"steps", e.steps},
                            {"simulated_time", e.simulated_time},
                            {"contact_records", e.contact_records},
                            {"max_contact_force", e.max_contact_force},
                            {"workspace_warnings", e.workspace_warnings},
                            {"final_tip", {e.final_tip.x(), e.final_tip.y(), e.final_tip.z()}},
                            {"failures", nlohmann::json::array()}};
    if (timings) entry["wall_time"] = e.wall_time;
    if (e.failed()) scene["failed"] = scene["failed"].get<long>() + 1;
    for (const Finding& f : e.findings) {
      counts[f.kind] = counts[f.kind].get<long>() + 1;
      nlohmann::json& kinds = scene["kinds"];
      kinds[f.kind] = kinds.value(f.kind, 0L) + 1;
      entry["failures"].push_back(f.kind);
      failures.push_back({{"episode", e.index},
                          {"seed", e.seed},
                          {"scene", e.scene},
                          {"kind", f.kind},
                          {"time", f.time},
                          {"step", f.step},
                          {"count", f.count},
                          {"message", f.message},
                          {"reproducer", e.reproducer.string()},
                          {"command", replay_command(e.duration)}});
    }
    list.push_back(std::move(entry));
  }
  j["counts"] = counts;
  j["per_scene"] = per_scene;
  j["failures"] = failures;
  j["episodes"] = list;
  return j;
}

std::string SoakReport::summary() const {
  std::ostringstream s;
  long steps = 0;
  for (const EpisodeResult& e : episodes) steps += e.steps;
  s << "soak: " << episodes.size() << " episodes of " << settings.episode.duration << " s (seed " << settings.seed
    << ") over " << slots.size() << " scenes, " << steps << " steps in " << wall_time << " s on "
    << thread_count(settings.jobs) << " threads: " << failed() << " failed\n";
  std::map<std::string, long> counts;
  for (const EpisodeResult& e : episodes)
    for (const Finding& f : e.findings) ++counts[f.kind];
  s << "episodes per kind of failure:";
  for (const std::string& k : failure_kinds())
    s << " " << k << " " << counts[k] << (k == failure_kinds().back() ? "\n" : ",");
  std::size_t width = 5;
  for (const SceneSlot& slot : slots) width = std::max(width, slot.name.size());
  char line[512];
  std::snprintf(line, sizeof line, "%-*s %8s %6s  %s\n", static_cast<int>(width), "scene", "episodes", "failed",
                "by kind");
  s << line;
  for (const SceneSlot& slot : slots) {
    long n = 0, f = 0;
    std::map<std::string, long> kinds;
    for (const EpisodeResult& e : episodes) {
      if (e.scene != slot.name) continue;
      ++n;
      if (e.failed()) ++f;
      for (const Finding& k : e.findings) ++kinds[k.kind];
    }
    std::string by;
    for (const auto& [k, c] : kinds) by += (by.empty() ? "" : ", ") + k + " " + std::to_string(c);
    std::snprintf(line, sizeof line, "%-*s %8ld %6ld  %s\n", static_cast<int>(width), slot.name.c_str(), n, f,
                  by.c_str());
    s << line;
  }
  long listed = 0;
  for (const EpisodeResult& e : episodes) {
    if (!e.failed()) continue;
    if (listed++ == 0) s << "failed episodes (episode, seed, scene: first failure; reproducer folder):\n";
    if (listed > 100) {
      s << "  ... (all in report.json)\n";
      break;
    }
    const Finding& f = e.findings.front();
    s << "  " << e.index << ", seed " << e.seed << ", " << e.scene << ": " << f.kind << " at t = " << f.time
      << " s: " << f.message << "; " << e.reproducer.string() << "\n";
  }
  return s.str();
}

}  // namespace mcrsim::soak
