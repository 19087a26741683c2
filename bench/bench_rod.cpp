// One implicit step of a clamped rod in free space under a rotating uniform field, against the node count:
// the cost per node and step must stay flat (O(n) assembly and block-tridiagonal solve).
#include <benchmark/benchmark.h>

#include <cmath>

#include "mcrsim/field/uniform_field.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"

namespace {

void BM_RodStep(benchmark::State& state) {
  using namespace mcrsim;
  const int elements = static_cast<int>(state.range(0)) - 1;
  SegmentSpec seg;
  seg.length = 0.2;
  seg.outer_diameter = 1.0e-3;
  seg.inner_diameter = 0.8e-3;
  seg.young_modulus = 40e6;
  seg.elements = elements;
  MagnetSpec magnet{0.0, 4e-3, 1.33e-3, 0.86e-3, 1.45};
  const Rod rod = discretize({seg}, {magnet});
  BackwardEulerStepper stepper(rod, StepperSettings{});
  UniformField field;
  RodState s = straight_state(rod, Pose{});
  StepLoads loads;
  loads.prescribed.push_back({0, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()});
  double t = 0.0;
  long iterations = 0;
  for (auto _ : state) {
    t += 0.02;
    field.command(0.01 * Eigen::Vector3d(std::cos(0.5 * t), std::sin(0.5 * t), 0.0), Eigen::Vector3d::Zero());
    iterations += stepper.step(s, 0.02, field, loads).iterations;
  }
  state.counters["nodes"] = static_cast<double>(rod.nodes());
  state.counters["newton_iterations"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["node_steps_per_second"] =
      benchmark::Counter(static_cast<double>(rod.nodes()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RodStep)->Arg(10)->Arg(25)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);

}  // namespace
