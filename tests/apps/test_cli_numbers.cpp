// Every number a subcommand reads from its command line is checked before anything runs: not finite (nan,
// inf) or out of range (-1 for a duration, 0 jobs for a sweep, ...) gives exit status 2 and names the flag.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace {

using mcrsim::test::Result;
using mcrsim::test::run;

struct BadNumber {
  std::string command;  // the subcommand with its required arguments (files need not exist: parsing comes first)
  std::string flag;
  std::vector<std::string> values;
};

const std::vector<BadNumber>& bad_numbers() {
  static const std::vector<BadNumber> cases{
      {"run scene.yaml", "--duration", {"nan", "-1"}},
      {"run scene.yaml", "--shape-every", {"nan", "-1"}},
      {"run scene.yaml", "--autopilot-speed", {"nan", "inf"}},
      {"run scene.yaml", "--autopilot-field", {"nan", "-1"}},
      {"run scene.yaml", "--autopilot-lookahead", {"nan", "0"}},
      {"run scene.yaml", "--autopilot-centering", {"nan", "-1"}},
      {"run scene.yaml", "--autopilot-lead", {"inf", "-1"}},
      {"sweep scene.yaml --set a=1 --out o", "--duration", {"nan", "-1"}},
      {"sweep scene.yaml --set a=1 --out o", "--jobs", {"0", "-1"}},
      {"bench", "--steps", {"0", "-5"}},
      {"bench", "--repeats", {"0", "nan"}},
      {"soak", "--episodes", {"-1", "nan"}},
      {"soak", "--duration", {"inf", "0"}},
      {"soak", "--budget", {"nan", "0"}},
      {"soak", "--jobs", {"-1", "nan"}},
      {"soak", "--random-vessels", {"-1"}},
      {"soak", "--max-field", {"nan", "-0.1"}},
      {"soak", "--min-speed", {"nan", "0.1"}},
      {"soak", "--max-speed", {"inf", "-0.1"}},
      {"anatomy aortic_arch", "--resolution", {"nan", "inf"}},
      {"field cal.yaml --out o.csv --grid", "--min", {"nan,0,0", "0,inf,0"}},
      {"field cal.yaml --out o.csv --grid", "--max", {"0,0,nan"}},
      {"field cal.yaml --out o.csv --grid", "--count", {"0,1,1", "-1,2,2"}},
      {"field cal.yaml --out o.csv --grid", "--currents", {"nan,1,1"}},
      {"field cal.yaml --out o.csv --grid", "--field", {"0,nan,0", "inf,0,0"}},
      {"compare --experiment e.csv --simulation s.csv", "--window", {"nan,1", "0,inf"}},
      {"compare --experiment e.csv --simulation s.csv", "--sim-shift", {"nan"}},
      {"compare --experiment e.csv --simulation s.csv", "--resample", {"nan", "0"}},
      {"compare --experiment e.csv --simulation s.csv", "--offset", {"nan,0"}},
      {"compare --experiment e.csv --simulation s.csv", "--waypoints", {"1,nan"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--start", {"nan"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--window", {"nan,1"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--sim-shift", {"inf"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--resample", {"0", "nan"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--offset", {"0,nan"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--position-weight", {"nan", "-1"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--angle-weight", {"inf", "-1"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--jobs", {"-1"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--max-iterations", {"-1"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--stages", {"0"}},
      {"identify scene.yaml --experiment e.csv --fit contact.friction", "--difference-step", {"0", "nan"}},
      {"render run --out o", "--slice-height", {"nan"}},
      {"render run --out o", "--fps", {"nan", "inf"}},
      {"render run --out o", "--scale", {"nan", "-1"}},
      {"render run --out o", "--origin", {"nan,0"}},
      {"render run --out o", "--diameter", {"nan", "0"}},
      {"render run --out o", "--marker-diameter", {"inf"}},
      {"render run --out o", "--marker-spacing", {"-1"}},
      {"track video --out o", "--crop", {"-1,0,10,10", "nan,0,1,1"}},
      {"track video --out o", "--green-hsv", {"nan,0,0,1,1,1", "0,0,0,1,1,300"}},
      {"track video --out o", "--blue-hsv", {"0,0,0,1,1,inf"}},
      {"track video --out o", "--scale", {"nan", "0"}},
      {"track video --out o", "--origin", {"inf,0"}},
      {"track video --out o", "--fps", {"nan", "-25"}},
      {"track video --out o", "--pair-distance", {"nan,0.02", "0.005,-1"}},
      {"export run --out o", "--scale", {"nan", "0"}},
      {"export run --out o --field", "--time", {"nan", "-1"}},
      {"export run --out o --field", "--min", {"nan,0,0"}},
      {"export run --out o --field", "--count", {"0,1,1"}},
      {"export run --out o --field", "--half-width", {"nan", "0"}},
      {"calibrate-emns m.csv --out o.yaml", "--sources-per-coil", {"0", "nan"}},
      {"calibrate-emns m.csv --out o.yaml", "--order", {"0", "9"}},
  };
  return cases;
}

TEST(CliNumbers, EveryBadValueOfEveryFlagIsExitStatusTwoNamingTheFlag) {
  const std::string help = run("--help").out;
  int checked = 0;
  for (const BadNumber& c : bad_numbers()) {
    const std::string sub = c.command.substr(0, c.command.find(' '));
    if (help.find(sub) == std::string::npos) continue;  // a subcommand left out of a partial build
    for (const std::string& v : c.values) {
      const Result r = run(c.command + " " + c.flag + "=" + v);
      EXPECT_EQ(r.status, 2) << c.command << " " << c.flag << " " << v << ": " << r.err;
      EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.command << " " << c.flag << " " << v << ": " << r.err;
      ++checked;
    }
  }
  EXPECT_GT(checked, 90);
}

TEST(CliNumbers, GoodValuesStillParse) {
  // The same flags with values in range reach the command (which then fails on the missing scene file, exit 2,
  // naming the file rather than a flag).
  const Result r = run("run no_such_scene.yaml --duration 0.5 --shape-every 3 --autopilot-speed 0.01");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no_such_scene.yaml"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--duration"), std::string::npos) << r.err;
}

}  // namespace
