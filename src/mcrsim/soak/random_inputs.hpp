#pragma once
// Random bounded operator inputs for soak episodes, and the seeded generator they are drawn from. The
// generator is our own (splitmix64 and 53-bit uniforms) so that a seed gives the same episode with any
// standard library.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace mcrsim::soak {

class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();                  // splitmix64
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  int below(int n);                      // 0 .. n-1
  bool chance(double p) { return uniform() < p; }
  Eigen::Vector3d direction();  // uniform on the unit sphere

 private:
  std::uint64_t state_;
};

// The seed of episode `index` of a soak run seeded with `seed`.
std::uint64_t episode_seed(std::uint64_t seed, long index);

struct InputRanges {
  double max_field = 0.025;   // T, magnitude drawn uniformly in [0, max_field], direction uniform on the sphere
  double min_speed = -0.02;   // m/s (retraction)
  double max_speed = 0.05;    // m/s
  double min_spacing = 0.25;  // s between rows
  double max_spacing = 1.0;
  double stall = 0.2;        // probability that a row stops the advancer
  double retraction = 0.25;  // probability that a (non-stalled) row retracts
  double reversal = 0.15;    // probability that a row is followed 10 ms later by the opposite speed
};

struct InputRow {
  double t = 0.0;
  Eigen::Vector3d field = Eigen::Vector3d::Zero();  // T
  double insertion_speed = 0.0;                     // m/s
};

// Piecewise-linear inputs from t = 0 to at least `duration`: rows every [min_spacing, max_spacing] s, each with
// a random field and a random speed (forward, retraction or a stall), some followed at once by a reversal.
std::vector<InputRow> random_inputs(Random& random, double duration, const InputRanges& ranges = {});

// Writes `t,bx,by,bz,insertion_speed` with 17 significant digits (read back bit for bit).
void write_inputs_csv(const std::vector<InputRow>& rows, const std::filesystem::path& path);

}  // namespace mcrsim::soak
