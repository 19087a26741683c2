#include "mcrsim/tracking/run_recording.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/analysis/tip_series.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::tracking {

const InstrumentShape& RunRecording::nearest(double time) const {
  const auto later =
      std::lower_bound(steps.begin(), steps.end(), time, [](const InstrumentShape& s, double t) { return s.time < t; });
  if (later == steps.begin()) return steps.front();
  if (later == steps.end()) return steps.back();
  const auto earlier = std::prev(later);
  return (later->time - time < time - earlier->time) ? *later : *earlier;
}

RunRecording read_run(const std::filesystem::path& run_dir) {
  const std::filesystem::path shapes_path = run_dir / "shapes.csv";
  const NumericCsv csv = read_numeric_csv(shapes_path);
  const Eigen::Index c_step = csv.require("step", "step number");
  const Eigen::Index c_t = csv.require("t", "time, s");
  const Eigen::Index c_node = csv.require("node", "node index, proximal to distal");
  const Eigen::Index c_x = csv.require("x", "node x, m");
  const Eigen::Index c_y = csv.require("y", "node y, m");
  const Eigen::Index c_z = csv.require("z", "node z, m");
  const Eigen::Index c_q[4] = {csv.require("qx", "node quaternion x"), csv.require("qy", "node quaternion y"),
                               csv.require("qz", "node quaternion z"), csv.require("qw", "node quaternion w")};
  if (csv.values.rows() == 0) throw InputError(shapes_path.string(), "", "expected at least one recorded step");

  struct Node {
    double index;
    Eigen::Vector3d position;
    Eigen::Quaterniond orientation;
  };
  std::map<double, std::pair<double, std::vector<Node>>> by_step;  // step -> (time, nodes)
  for (Eigen::Index r = 0; r < csv.values.rows(); ++r) {
    const auto row = csv.values.row(r);
    const Eigen::Quaterniond q(row(c_q[3]), row(c_q[0]), row(c_q[1]), row(c_q[2]));
    if (q.norm() < 1e-12) {
      throw InputError(shapes_path.string(), "line " + std::to_string(csv.lines[static_cast<std::size_t>(r)]),
                       "expected a non-zero node quaternion");
    }
    auto& entry = by_step[row(c_step)];
    entry.first = row(c_t);
    entry.second.push_back({row(c_node), {row(c_x), row(c_y), row(c_z)}, q.normalized()});
  }

  RunRecording run;
  for (auto& [step, entry] : by_step) {
    auto& nodes = entry.second;
    std::sort(nodes.begin(), nodes.end(), [](const Node& a, const Node& b) { return a.index < b.index; });
    InstrumentShape shape;
    shape.time = entry.first;
    for (const auto& n : nodes) shape.nodes.push_back(n.position);
    shape.tip_position = nodes.back().position;
    shape.tip_orientation = nodes.back().orientation;
    run.steps.push_back(std::move(shape));
  }
  std::stable_sort(run.steps.begin(), run.steps.end(),
                   [](const InstrumentShape& a, const InstrumentShape& b) { return a.time < b.time; });

  const std::filesystem::path tip_path = run_dir / "tip.csv";
  if (std::filesystem::exists(tip_path)) {
    const analysis::TipSeries tip = analysis::read_tip_series(tip_path);
    if (tip.format != analysis::TipSeriesFormat::mcrsim_tip || tip.size() == 0) {
      throw InputError(tip_path.string(), "line 1 (header)", "expected an mcrsim tip.csv (t,x,y,z,qx,qy,qz,qw)");
    }
    // Each step takes the tip row nearest in time (tip.csv may be written more often than shapes.csv).
    std::vector<double> tip_times(static_cast<std::size_t>(tip.size()));
    for (Eigen::Index r = 0; r < tip.size(); ++r) tip_times[static_cast<std::size_t>(r)] = tip.samples(r, 0);
    if (!std::is_sorted(tip_times.begin(), tip_times.end())) {
      throw InputError(tip_path.string(), "t", "expected times in increasing order");
    }
    for (auto& shape : run.steps) {
      const auto later = std::lower_bound(tip_times.begin(), tip_times.end(), shape.time);
      auto best = later == tip_times.end() ? std::prev(later) : later;
      if (later != tip_times.begin() && later != tip_times.end() &&
          shape.time - *std::prev(later) <= *later - shape.time) {
        best = std::prev(later);
      }
      const auto best_row = static_cast<Eigen::Index>(best - tip_times.begin());
      const auto row = tip.samples.row(best_row);
      namespace col = analysis::tip_column;
      shape.tip_position = {row(col::x), row(col::y), row(col::z)};
      shape.tip_orientation = Eigen::Quaterniond(row(col::qw), row(col::qx), row(col::qy), row(col::qz)).normalized();
    }
  }
  return run;
}

}  // namespace mcrsim::tracking
