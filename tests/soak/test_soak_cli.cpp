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
  const std::string command = "cd '" + dir.string() + "' && '" + std::string(MCRSIM_CLI) + "' " + arguments + " >/dev/null 2>'" +
                              err.string() + "'";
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
  const Result r = run("soak --episodes 3 --duration 0.4 --jobs 2 --random-vessels 0 --only planar_vasculature --scenes '" +
                           scenes + "' --inject flipped-walls --out soak",
                       dir);
  ASSERT_EQ(r.status, 3) << r.err;
  const nlohmann::json report = read_json(dir / "soak/report.json");
  EXPECT_EQ(report["counts"]["wall_escape"], 3);
  ASSERT_EQ(report["episodes"].size(), 3u);
  for (const auto& e : report["episodes"]) {
    const fs::path folder = dir / "soak/reproducers" / (std::to_string(e["episode"].get<long>()) + "-planar_vasculature");
    ASSERT_TRUE(fs::exists(folder / "scene.yaml")) << folder;
    const Result replay = run("run scene.yaml --inputs inputs.csv --duration 0.4 --out replay --quiet", folder);
    ASSERT_EQ(replay.status, 0) << replay.err;
    const nlohmann::json summary = read_json(folder / "replay/summary.json");
    EXPECT_EQ(summary["steps"], e["steps"]);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(summary["final_tip"]["position"][k].get<double>(), e["final_tip"][k].get<double>());
  }
}

TEST(SoakCli, BadSettingsNameTheFlag) {
  const fs::path dir = mcrsim::test::fresh_folder("soak_cli/bad");
  for (const std::string flag : {"--episodes=-1", "--duration=nan", "--duration=0", "--budget=inf", "--jobs=-2",
                                 "--random-vessels=-1", "--max-field=nan", "--min-speed=0.1", "--max-speed=-1",
                                 "--inject=nothing", "--seed=nan"}) {
    const Result r = run("soak " + flag + " --out soak", dir);
    EXPECT_EQ(r.status, 2) << flag << ": " << r.err;
    EXPECT_NE(r.err.find(flag.substr(0, flag.find("="))), std::string::npos) << flag << ": " << r.err;
  }
  const Result missing = run("soak --scenes no_such_folder --out soak", dir);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("--scenes"), std::string::npos) << missing.err;
}

}  // namespace
