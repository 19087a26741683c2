// One implicit step of a clamped rod in free space under a rotating uniform field, against the node count:
// the cost per node and step must stay flat (O(n) assembly and block-tridiagonal solve). And the kernels of a
// Newton iteration one by one: a rod element (residual only; with the exact tangent; with the damping's material
// tangent too) and the block-tridiagonal factorisation and solve.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mcrsim/field/uniform_field.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/rod/forces/cosserat_element.hpp"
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
  state.counters["newton_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["node_steps_per_second"] =
      benchmark::Counter(static_cast<double>(rod.nodes()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RodStep)
    ->Arg(10)
    ->Arg(25)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(400)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);

// A bent, twisted, stretched element of the bench instrument's distal segment.
void BM_Element(benchmark::State& state) {
  using namespace mcrsim;
  SegmentSpec seg;
  seg.length = 0.11;
  seg.outer_diameter = 1.0e-3;
  seg.inner_diameter = 0.8e-3;
  seg.young_modulus = 40e6;
  seg.elements = 7;
  const Rod rod = discretize({seg}, {});
  const ElementProperties& element = rod.elements[0];
  const double L = element.rest_length;
  const Eigen::Vector3d xa(0.0, 0.0, 0.0), xb(L * 0.99, L * 0.1, -L * 0.05);
  const Eigen::Quaterniond qa(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()));
  const Eigen::Quaterniond qb(Eigen::AngleAxisd(0.35, Eigen::Vector3d(-0.2, 0.6, 0.7).normalized()));
  const int mode = static_cast<int>(state.range(0));  // 0: residual, 1: exact tangent, 2: and material tangent
  Vector6d ga = Vector6d::Zero(), gb = Vector6d::Zero();
  std::vector<Matrix6d> blocks(8, Matrix6d::Zero());
  const ElementBlocks full{&blocks[0], &blocks[1], &blocks[2], &blocks[3], true};
  const ElementBlocks material{&blocks[4], &blocks[5], &blocks[6], &blocks[7], true};
  for (auto _ : state) {
    benchmark::DoNotOptimize(add_cosserat_element(xa, qa, xb, qb, element, ga, gb, mode >= 1 ? &full : nullptr,
                                                  mode == 2 ? &material : nullptr));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Element)->Arg(0)->Arg(1)->Arg(2)->ArgName("tangents");

// Factorisation and one solve of a 66-node Newton matrix (the bench instrument's size).
void BM_BlockTridiagonal(benchmark::State& state) {
  using namespace mcrsim;
  const int n = 66;
  BlockTridiagonal a;
  a.resize(n);
  for (int i = 0; i < n; ++i) {
    a.diag(i) = Matrix6d::Random() + 8.0 * Matrix6d::Identity();
    if (i > 0) a.lower(i) = Matrix6d::Random();
    if (i + 1 < n) a.upper(i) = Matrix6d::Random();
  }
  const std::vector<Vector6d> rhs(static_cast<std::size_t>(n), Vector6d::Ones());
  std::vector<Vector6d> b = rhs;
  const bool factorise = state.range(0) == 0;
  if (!factorise) a.factor();
  for (auto _ : state) {
    if (factorise) {
      benchmark::DoNotOptimize(a.factor());
    } else {
      std::copy(rhs.begin(), rhs.end(), b.begin());  // the same right-hand side each time (no denormals)
      a.solve(b);
    }
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_BlockTridiagonal)->Arg(0)->Arg(1)->ArgName("solve");

}  // namespace
