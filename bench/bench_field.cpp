// Field model speed: the actuation matrices are evaluated for every magnet in every Newton iteration.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/mpem.hpp"

namespace {

// ../shared next to the repository (this file is <repo>/bench/bench_field.cpp), or $MCRSIM_SHARED_DIR.
std::string navion_path() {
  const char* env = std::getenv("MCRSIM_SHARED_DIR");
  const std::filesystem::path shared =
      env ? std::filesystem::path(env)
          : std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "shared";
  return (shared / "data" / "navion" / "Navion_2_Calibration_24-02-2020.yaml").string();
}
const std::string kNavion = navion_path();

std::vector<Eigen::Vector3d> points() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 256; ++i) p.emplace_back(u(rng), u(rng), u(rng));
  return p;
}

// A(p) and the packed gradient actuation of the Navion calibration (3 coils x 3 dipole sources).
void BM_NavionActuationAndGradient(benchmark::State& state) {
  if (!std::filesystem::exists(kNavion)) {
    state.SkipWithError(("missing " + kNavion).c_str());
    return;
  }
  const mcrsim::MpemCalibration cal = mcrsim::MpemCalibration::load(kNavion);
  const auto p = points();
  mcrsim::FieldActuation A(3, 3);
  mcrsim::GradientActuation G(5, 3);
  std::size_t i = 0;
  for (auto _ : state) {
    mcrsim::actuation(cal, p[i++ & 255], A, G);
    benchmark::DoNotOptimize(A.data());
    benchmark::DoNotOptimize(G.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NavionActuationAndGradient);

// Field and gradient of the Navion eMNS for its current currents (what a magnet sees), with and without dG/dp.
void BM_NavionEmnsSample(benchmark::State& state) {
  if (!std::filesystem::exists(kNavion)) {
    state.SkipWithError(("missing " + kNavion).c_str());
    return;
  }
  auto cal = std::make_shared<mcrsim::MpemCalibration>(mcrsim::MpemCalibration::load(kNavion));
  mcrsim::CurrentDrivenEmns emns(cal, mcrsim::EmnsSettings{});
  emns.command(Eigen::Vector3d(0.0, 0.02, 0.0), Eigen::Vector3d::Zero());
  const auto p = points();
  const bool with_derivative = state.range(0) != 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const mcrsim::FieldSample s = emns.sample(p[i++ & 255], with_derivative);
    benchmark::DoNotOptimize(s.gradient.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NavionEmnsSample)->Arg(0)->Arg(1);

// The default three-coil system from geometry (elliptic integrals; dG/dp by differences).
void BM_DefaultCoilsSample(benchmark::State& state) {
  auto coils = std::make_shared<mcrsim::CoilSystem>(mcrsim::default_three_coil_system());
  mcrsim::CurrentDrivenEmns emns(coils, mcrsim::EmnsSettings{});
  emns.command(Eigen::Vector3d(0.0, 0.02, 0.0), Eigen::Vector3d::Zero());
  const auto p = points();
  const bool with_derivative = state.range(0) != 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const mcrsim::FieldSample s = emns.sample(p[i++ & 255], with_derivative);
    benchmark::DoNotOptimize(s.gradient.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DefaultCoilsSample)->Arg(0)->Arg(1);

// Currents for a desired field at the centre (one command per time step).
void BM_DefaultCoilsCommand(benchmark::State& state) {
  auto coils = std::make_shared<mcrsim::CoilSystem>(mcrsim::default_three_coil_system());
  mcrsim::EmnsSettings settings;
  settings.max_current = coils->max_current();
  mcrsim::CurrentDrivenEmns emns(coils, settings);
  for (auto _ : state) {
    emns.command(Eigen::Vector3d(0.0, 0.02, 0.005), Eigen::Vector3d::Zero());
    benchmark::DoNotOptimize(emns.currents().data());
  }
}
BENCHMARK(BM_DefaultCoilsCommand);

}  // namespace
