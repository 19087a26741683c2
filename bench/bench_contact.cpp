// Contact queries and the friction solve at the sizes of a simulation step: a 65-segment rod in
// the shared planar phantom and aorta meshes, and 3 or 20 frictional contacts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <vector>

#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/friction_solver.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/contact/swept_check.hpp"

namespace {

using mcrsim::CollisionMesh;
using mcrsim::ProximityOptions;
using mcrsim::RodSegment;

std::filesystem::path shared_meshes() {
  if (const char* env = std::getenv("MCRSIM_SHARED_DIR")) return std::filesystem::path(env) / "data" / "meshes";
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "shared" / "data" / "meshes";
}

const CollisionMesh* load(const char* name, bool flip) {
  const auto file = shared_meshes() / name;
  if (!std::filesystem::exists(file)) return nullptr;
  mcrsim::MeshPlacement placement;
  placement.scale = 1e-3;
  placement.flip_normals = flip;
  return new CollisionMesh(mcrsim::load_mesh(file, placement).mesh);
}

const CollisionMesh* phantom() {
  static const CollisionMesh* mesh = load("flat_model_circles.stl", false);
  return mesh;
}
const CollisionMesh* aorta() {
  static const CollisionMesh* mesh = load("J2-Naviworks.stl", true);  // as stored, normals face out of the lumen
  return mesh;
}

std::vector<RodSegment> chain(const std::vector<Eigen::Vector3d>& nodes, double radius) {
  std::vector<RodSegment> segments;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) segments.push_back({nodes[i], nodes[i + 1], radius});
  return segments;
}

// 66 nodes from the access point up the lumen: each step goes on along the current heading and is
// then pushed away from the nearest wall, which keeps it near the lumen's middle. `hug` then moves
// every node towards its nearest wall until `hug` remains between the axis and the wall.
std::vector<Eigen::Vector3d> aorta_path(const CollisionMesh& mesh, double step, double hug) {
  Eigen::Vector3d p(-0.075, -0.001, -0.020);
  Eigen::Vector3d heading = Eigen::Vector3d(1, 0, 1).normalized();
  std::vector<Eigen::Vector3d> nodes{p};
  for (int i = 0; i < 65; ++i) {
    Eigen::Vector3d q = p + step * heading;
    for (int it = 0; it < 40; ++it) {
      const auto cp = mesh.closest_point(q);
      Eigen::Vector3d push = (q - cp.point).normalized() * (cp.signed_distance >= 0.0 ? 1.0 : -1.0);
      push -= push.dot(heading) * heading;
      q += 2e-4 * push;
    }
    heading = (q - p).normalized();
    nodes.push_back(q);
    p = q;
  }
  if (hug > 0.0)
    for (auto& n : nodes) {
      const auto cp = mesh.closest_point(n);
      if (cp.signed_distance > hug) n = cp.point + hug * (n - cp.point).normalized();
    }
  return nodes;
}

void run_proximity(benchmark::State& state, const CollisionMesh* mesh, const std::vector<RodSegment>& rod,
                   const ProximityOptions& options) {
  std::vector<mcrsim::ContactCandidate> contacts;
  for (auto _ : state) {
    mesh->proximity(rod, options, contacts);
    benchmark::DoNotOptimize(contacts.data());
  }
  state.counters["candidates"] = static_cast<double>(contacts.size());
  state.counters["segments"] = static_cast<double>(rod.size());
}

void BM_ProximityPlanarPhantom(benchmark::State& state) {
  const CollisionMesh* mesh = phantom();
  if (mesh == nullptr) return state.SkipWithError("shared mesh flat_model_circles.stl not found");
  // The reference scene's entry (-40, 10, 2) mm heading +x, a 0.9 mm wire in mid-plane with a
  // gentle wave, 2 mm segments; probes every 1 mm, alarm 1 mm. The mesh is the obstacles' walls
  // (the plane is kept by the scene), so the candidates are the obstacles the rod passes.
  std::vector<Eigen::Vector3d> nodes;
  for (int i = 0; i <= 65; ++i) nodes.emplace_back(-0.040 + 0.002 * i, 0.010 + 0.004 * std::sin(0.15 * i), 0.002);
  ProximityOptions options;
  options.alarm_distance = 0.001;
  options.max_sample_spacing = 0.001;
  run_proximity(state, mesh, chain(nodes, 0.00045), options);
}
BENCHMARK(BM_ProximityPlanarPhantom)->Unit(benchmark::kMicrosecond);

void BM_ProximityAorta(benchmark::State& state) {
  const CollisionMesh* mesh = aorta();
  if (mesh == nullptr) return state.SkipWithError("shared mesh J2-Naviworks.stl not found");
  const double hug = static_cast<double>(state.range(0)) * 1e-4;  // axis-to-wall distance, m (0: centred)
  ProximityOptions options;
  options.alarm_distance = 0.002;
  options.max_sample_spacing = 0.002;
  run_proximity(state, mesh, chain(aorta_path(*mesh, 0.005, hug), 0.001), options);
}
// 0: along the lumen's middle; 15: every node 1.5 mm from a wall (0.5 mm gap for a 1 mm radius).
BENCHMARK(BM_ProximityAorta)->Arg(0)->Arg(15)->Unit(benchmark::kMicrosecond);

void BM_SweptCheckAorta(benchmark::State& state) {
  const CollisionMesh* mesh = aorta();
  if (mesh == nullptr) return state.SkipWithError("shared mesh J2-Naviworks.stl not found");
  const std::vector<Eigen::Vector3d> before = aorta_path(*mesh, 0.005, 0.0015);
  std::vector<Eigen::Vector3d> after = before;
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0.0, 2e-4);  // 0.2 mm per node and step
  for (auto& p : after) p += Eigen::Vector3d(g(rng), g(rng), g(rng));
  for (auto _ : state) benchmark::DoNotOptimize(mcrsim::first_wall_crossing(*mesh, before, after));
}
BENCHMARK(BM_SweptCheckAorta)->Unit(benchmark::kMicrosecond);

// A compliance with the structure of a rod's contacts: neighbours coupled, decaying along the rod.
void BM_FrictionSolve(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(3 * k, 3 * k);
  for (int i = 0; i < 3 * k; ++i)
    for (int j = 0; j < 3 * k; ++j)
      w(i, j) = (i % 3 == j % 3 ? 1.0 : 0.1 * (i != j)) * std::exp(-std::abs(i / 3 - j / 3) / 2.0);
  w += 0.2 * Eigen::MatrixXd::Identity(3 * k, 3 * k);
  std::mt19937 rng(2);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(3 * k);
  for (int i = 0; i < 3 * k; ++i) b[i] = i % 3 == 0 ? -1.0 + 0.3 * g(rng) : 0.5 * g(rng);
  const std::vector<double> mu(static_cast<std::size_t>(k), 0.1);
  mcrsim::FrictionSolverOptions options;
  options.tolerance = 1e-8;
  int iterations = 0;
  for (auto _ : state) {
    const auto s = mcrsim::solve_coulomb_friction(w, b, mu, {}, options);
    iterations = s.iterations;
    benchmark::DoNotOptimize(s.impulse.data());
  }
  state.counters["sweeps"] = iterations;
}
BENCHMARK(BM_FrictionSolve)->Arg(3)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace
