// Shards of a sweep (job arrays): the shards together run every design once, and merged they give the
// table of one run; an incomplete or mixed set is refused. A failing design is recorded with its reason
// and the others finish. The task columns carry the run's peak forces.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mcrsim/core/error.hpp"
#include "mcrsim/sweep/shards.hpp"
#include "mcrsim/sweep/sweep.hpp"
#include "sweep_fixtures.hpp"

namespace mcrsim {
namespace {

using ::testing::HasSubstr;

// The table as cells, without the columns that hold wall-clock times (the only ones that differ between runs).
std::vector<std::vector<std::string>> cells_without_wall_times(const std::filesystem::path& file) {
  std::istringstream text(test::read_bytes(file));
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> keep;
  for (std::string line; std::getline(text, line);) {
    const std::vector<std::string> fields = split_csv_line(line);
    if (keep.empty()) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i] != "wall_time" && fields[i] != "steps_per_second") keep.push_back(i);
      }
    }
    rows.emplace_back();
    for (const std::size_t i : keep) rows.back().push_back(i < fields.size() ? fields[i] : "<missing>");
  }
  return rows;
}

SweepOptions three_designs(const std::filesystem::path& dir, const std::string& out) {
  const auto scene = test::write_file(dir / "scene.yaml", test::kCantileverScene);
  const auto inputs =
      test::write_file(dir / "inputs.csv", "t,bx,by,bz,insertion_speed\n0,0.02,0,0,0\n0.2,0,0.02,0,0\n");
  return {scene,
          {parse_sweep_parameter("instrument.segments[1].length=0.014,0.034,0.054"),
           parse_sweep_parameter("instrument.segments[1].node_density=150")},
          inputs,
          0.3,
          1,
          dir / out};
}

TEST(SweepShards, ParsesKOfN) {
  EXPECT_EQ(parse_shard("2/4"), std::make_pair(2, 4));
  EXPECT_EQ(parse_shard("1/1"), std::make_pair(1, 1));
  for (const char* bad : {"0/4", "5/4", "2", "a/b", "2/4/1", "-1/4"}) {
    try {
      parse_shard(bad);
      ADD_FAILURE() << "no error for " << bad;
    } catch (const InputError& e) {
      EXPECT_THAT(e.file(), HasSubstr("--shard"));
      EXPECT_THAT(e.expected(), HasSubstr("1 <= K <= N"));
    }
  }
}

TEST(SweepShards, SplitsQuotedFieldsAsTheTableWritesThem) {
  EXPECT_EQ(split_csv_line("a,\"b, c\",\"say \"\"x\"\"\",,d"),
            (std::vector<std::string>{"a", "b, c", "say \"x\"", "", "d"}));
}

TEST(SweepShards, MergedShardsEqualOneRun) {
  const auto dir = test::fresh_dir("");
  const SweepOptions one = three_designs(dir, "one");
  const auto rows = run_sweep(one);
  ASSERT_EQ(rows.size(), 3u);

  // Two shards into one folder, as two tasks of a job array on a shared file system.
  std::set<std::string> folders;
  for (int k = 1; k <= 2; ++k) {
    SweepOptions shard = three_designs(dir, "sharded");
    shard.shard = k;
    shard.shards = 2;
    for (const SweepRow& row : run_sweep(shard)) EXPECT_TRUE(folders.insert(row.design.folder).second);
  }
  EXPECT_EQ(folders.size(), 3u);  // every design once
  EXPECT_FALSE(std::filesystem::exists(dir / "sharded" / "sweep.csv"));
  EXPECT_EQ(cells_without_wall_times(dir / "sharded" / "sweep-shard-1-of-2.csv").size(), 3u);  // designs 0 and 2
  EXPECT_EQ(cells_without_wall_times(dir / "sharded" / "sweep-shard-2-of-2.csv").size(), 2u);  // design 1

  EXPECT_EQ(merge_sweep_shards({dir / "sharded"}, dir / "sharded"), 3u);
  const auto merged = cells_without_wall_times(dir / "sharded" / "sweep.csv");
  EXPECT_EQ(merged, cells_without_wall_times(one.out / "sweep.csv"));
  ASSERT_EQ(merged.size(), 4u);
  for (const SweepRow& row : rows) {
    EXPECT_EQ(test::read_bytes(one.out / row.design.folder / "tip.csv"),
              test::read_bytes(dir / "sharded" / row.design.folder / "tip.csv"));
  }

  // Shards in separate folders are merged into a third, folders copied.
  SweepOptions a = three_designs(dir, "a");
  a.shard = 1;
  a.shards = 2;
  run_sweep(a);
  SweepOptions b = three_designs(dir, "b");
  b.shard = 2;
  b.shards = 2;
  run_sweep(b);
  EXPECT_EQ(merge_sweep_shards({dir / "a", dir / "b"}, dir / "merged"), 3u);
  EXPECT_EQ(cells_without_wall_times(dir / "merged" / "sweep.csv"), cells_without_wall_times(one.out / "sweep.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "merged" / rows[1].design.folder / "shapes.csv"));
}

TEST(SweepShards, AnIncompleteOrMixedSetIsRefused) {
  const auto dir = test::fresh_dir("");
  SweepOptions first = three_designs(dir, "out");
  first.shard = 1;
  first.shards = 2;
  run_sweep(first);
  try {
    merge_sweep_shards({dir / "out"}, dir / "out");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.expected(), HasSubstr("missing: 2"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "sweep.csv"));

  // A shard of another split of the designs.
  SweepOptions other = three_designs(dir, "out");
  other.shard = 2;
  other.shards = 3;
  run_sweep(other);
  try {
    merge_sweep_shards({dir / "out"}, dir / "out");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.expected(), HasSubstr("shard K of 2"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "sweep.csv"));
}

TEST(Sweep, AFailingDesignIsRecordedWithItsReasonAndTheOthersFinish) {
  const auto dir = test::fresh_dir("");
  std::string scene = test::kCantileverScene;
  scene += "solver: {max_iterations: 25, max_halvings: 5}\n";
  SweepOptions o = three_designs(dir, "out");
  test::write_file(o.scene, scene);
  // One Newton iteration and no step cut cannot follow the field's turn.
  o.parameters = {parse_sweep_parameter("solver.max_halvings=0"), parse_sweep_parameter("solver.max_iterations=25,1")};
  o.jobs = 2;
  const auto rows = run_sweep(o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[0].result.finished()) << rows[0].result.error;
  EXPECT_EQ(rows[0].result.steps, 15);
  EXPECT_FALSE(rows[1].result.finished());
  EXPECT_FALSE(rows[1].result.error.empty());
  const auto cells = cells_without_wall_times(o.out / "sweep.csv");
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[1][2], "finished");
  EXPECT_EQ(cells[2][2], "failed");
  EXPECT_EQ(cells[2].back(), rows[1].result.error);
  // The failed run keeps what it wrote, with the reason in its summary.
  const auto summary = nlohmann::json::parse(test::read_bytes(o.out / rows[1].design.folder / "summary.json"));
  EXPECT_EQ(summary["status"], "failed");
  EXPECT_EQ(summary["error"], rows[1].result.error);
}

TEST(Sweep, TheTableHoldsTheTaskColumns) {
  const auto dir = test::fresh_dir("");
  const SweepOptions o = three_designs(dir, "out");
  const auto rows = run_sweep(o);
  std::istringstream text(test::read_bytes(o.out / "sweep.csv"));
  std::string header, line;
  std::getline(text, header);
  const std::vector<std::string> names = split_csv_line(header);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return static_cast<std::size_t>(it - names.begin());
  };
  std::getline(text, line);
  const std::vector<std::string> first = split_csv_line(line);
  ASSERT_EQ(first.size(), names.size());
  // No task in this scene: the target columns are empty; no wall: no contact force; no advancer.
  EXPECT_EQ(first[column("target_reached")], "");
  EXPECT_EQ(first[column("first_reached_time")], "");
  EXPECT_EQ(std::stod(first[column("max_contact_force")]), rows[0].result.max_contact_force);
  EXPECT_EQ(rows[0].result.max_contact_force, 0.0);
  EXPECT_EQ(std::stod(first[column("max_advancer_force")]), rows[0].result.max_advancer_force);
  EXPECT_FALSE(rows[0].result.has_target);
}

}  // namespace
}  // namespace mcrsim
