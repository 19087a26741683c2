// `mcrsim soak` as a user runs it: a planted fault gives exit status 3, a report with its count, and reproducer
// folders that `mcrsim run` replays to the same final tip, bit for bit; bad settings give exit status 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "temp_folder.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string err;
};

Result run(const std::string& arguments, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string command = "cd '" + dir.string() + "' && '" + std::string(MCRSIM_CLI) + "' " + arguments +
                              " >/dev/null 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  Result r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

TEST(SoakCli, PlantedFaultGivesReproducersThatRunReplaysBitForBit) {
  const fs::path dir = mcrsim::test::fresh_folder("soak_cli/flipped");
  const std::string scenes = std::string(MCRSIM_SOURCE_DIR) + "/scenes";
  const Result r =
      run("soak --episodes 3 --duration 0.4 --jobs 2 --random-vessels 0 --only planar_vasculature --scenes '" + scenes +
              "' --inject flipped-walls --out soak",
          dir);
  ASSERT_EQ(r.status, 3) << r.err;
  const nlohmann::json report = read_json(dir / "soak/report.json");
  EXPECT_EQ(report["counts"]["wall_escape"], 3);
  ASSERT_EQ(report["episodes"].size(), 3u);
  for (const auto& e : report["episodes"]) {
    const fs::path folder =
        dir / "soak/reproducers" / (std::to_string(e["episode"].get<long>()) + "-planar_vasculature");
    ASSERT_TRUE(fs::exists(folder / "scene.yaml")) << folder;
    const Result replay = run("run scene.yaml --inputs inputs.csv --duration 0.4 --out replay --quiet", folder);
    ASSERT_EQ(replay.status, 0) << replay.err;
    const nlohmann::json summary = read_json(folder / "replay/summary.json");
    EXPECT_EQ(summary["steps"], e["steps"]);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(summary["final_tip"]["position"][k].get<double>(), e["final_tip"][k].get<double>());
  }
}

TEST(SoakCli, BadSettingsNameTheFlag) {
  const fs::path dir = mcrsim::test::fresh_folder("soak_cli/bad");
  for (const std::string flag :
       {"--episodes=-1", "--duration=nan", "--duration=0", "--budget=inf", "--jobs=-2", "--random-vessels=-1",
        "--max-field=nan", "--min-speed=0.1", "--max-speed=-1", "--inject=nothing", "--seed=nan"}) {
    const Result r = run("soak " + flag + " --out soak", dir);
    EXPECT_EQ(r.status, 2) << flag << ": " << r.err;
    EXPECT_NE(r.err.find(flag.substr(0, flag.find("="))), std::string::npos) << flag << ": " << r.err;
  }
  const Result missing = run("soak --scenes no_such_folder --out soak", dir);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("--scenes"), std::string::npos) << missing.err;
}

// The shared aorta (millimetres, normals outward as stored) as a user loads it: each missing key is exit status 2
// naming it, before anything is written.
TEST(MeshChecksCli, SharedAortaWithoutScaleOrFlipNormals) {
  const fs::path mesh = fs::path(MCRSIM_SHARED_DIR) / "data/meshes/J2-Naviworks.stl";
  if (!fs::exists(mesh)) GTEST_SKIP() << "needs " << mesh << " (../shared is absent)";
  const fs::path dir = mcrsim::test::fresh_folder("soak_cli/j2");
  const auto run_with = [&](const std::string& placement) {
    std::ofstream(dir / "scene.yaml") << "instrument:\n  preset: aa_medium\n"
                                         "  base: {position: [-0.075, -0.001, -0.020], orientation: [0, "
                                         "-0.3826834323650898, 0, 0.9238795325112867]}\n"
                                         "  insertion: 0.02\nenvironment:\n  - {mesh: "
                                      << mesh.string() << placement << "}\n";
    fs::remove_all(dir / "out");
    return run("run scene.yaml --duration 0.1 --out out --quiet", dir);
  };
  const Result no_flip = run_with(", scale: 0.001");
  EXPECT_EQ(no_flip.status, 2) << no_flip.err;
  EXPECT_NE(no_flip.err.find("environment[0].flip_normals"), std::string::npos) << no_flip.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const Result no_scale = run_with(", flip_normals: true");
  EXPECT_EQ(no_scale.status, 2) << no_scale.err;
  EXPECT_NE(no_scale.err.find("environment[0].scale"), std::string::npos) << no_scale.err;
  const Result good = run_with(", scale: 0.001, flip_normals: true");
  ASSERT_EQ(good.status, 0) << good.err;
  const nlohmann::json summary = read_json(dir / "out/summary.json");
  ASSERT_EQ(summary["environment"].size(), 1u);
  EXPECT_FALSE(summary["environment"][0]["closed"].get<bool>());
  EXPECT_GT(summary["environment"][0]["open_boundaries"].get<long>(), 0);
}

}  // namespace
