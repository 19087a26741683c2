// The coil-driven eMNS on the command line: `mcrsim run` writes currents.csv and warns, on the progress line's
// stream and at the end, when a current limit cut the commanded field short; `mcrsim export --field` writes the
// field of the run's currents on a grid, and refuses a run whose eMNS has no coils.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.hpp"

namespace {

using mcrsim::test::run;
namespace fs = std::filesystem;

fs::path scene_with_limit(double limit) {
  const fs::path dir = mcrsim::test::fresh_folder("cli_emns_scene");
  const fs::path scenes = fs::path(MCRSIM_SOURCE_DIR) / "scenes";
  std::ifstream in(scenes / "planar_calibration_coils.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "control: center,";
  text.replace(text.find(from), from.size(), "control: center, max_current: " + std::to_string(limit) + ",");
  const std::string inputs = "inputs: planar_calibration_coils_inputs.csv";
  text.replace(text.find(inputs), inputs.size(),
               "inputs: " + (scenes / "planar_calibration_coils_inputs.csv").string());
  std::ofstream(dir / "limited.yaml") << text;
  return dir / "limited.yaml";
}

TEST(CliEmns, RunWritesCurrentsAndWarnsOfSaturation) {
  const fs::path out = mcrsim::test::fresh_folder("cli_emns_run");
  const auto r = run("run '" + scene_with_limit(20.0).string() + "' --duration 4 --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "currents.csv"));
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("saturated the coils (field error up to"), std::string::npos) << r.err;
  std::ifstream header(out / "currents.csv");
  std::string first;
  std::getline(header, first);
  EXPECT_EQ(first, "t,i0,i1,i2,saturated");

  // No warning where the limits are not met.
  const fs::path calm = mcrsim::test::fresh_folder("cli_emns_calm");
  const auto c = run("run '" + scene_with_limit(50.0).string() + "' --duration 4 --out '" + calm.string() + "'");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(c.err.find("warning"), std::string::npos) << c.err;

  const auto e =
      run("export '" + out.string() + "' --field --time 2 --count 3,3,1 --out '" + (out / "field").string() + "'");
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_TRUE(fs::exists(out / "field" / "field_2.000.vtp")) << e.out;
  EXPECT_TRUE(fs::exists(out / "field" / "field_2.000.csv")) << e.out;
}

TEST(CliEmns, ExportOfAnIdealFieldRunNamesTheEmnsType) {
  const fs::path out = mcrsim::test::fresh_folder("cli_emns_uniform");
  const fs::path scene = fs::path(MCRSIM_SOURCE_DIR) / "scenes" / "planar_calibration.yaml";
  ASSERT_EQ(run("run '" + scene.string() + "' --duration 0.1 -q --out '" + out.string() + "'").status, 0);
  EXPECT_FALSE(fs::exists(out / "currents.csv"));
  const auto e = run("export '" + out.string() + "' --field --out '" + (out / "field").string() + "'");
  EXPECT_EQ(e.status, 2);
  EXPECT_NE(e.err.find("emns.type"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(out / "field"));
}

}  // namespace
