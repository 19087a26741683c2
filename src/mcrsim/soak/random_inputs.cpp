#include "mcrsim/soak/random_inputs.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "mcrsim/core/error.hpp"

namespace mcrsim::soak {

std::uint64_t Random::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double Random::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Random::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

int Random::below(int n) { return static_cast<int>(uniform() * n); }

Eigen::Vector3d Random::direction() {
  const double z = uniform(-1.0, 1.0);
  const double phi = uniform(0.0, 2.0 * std::numbers::pi);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

std::uint64_t episode_seed(std::uint64_t seed, long index) {
  Random r(seed ^ (0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(index + 1)));
  r.next();
  return r.next();
}

std::vector<InputRow> random_inputs(Random& random, double duration, const InputRanges& ranges) {
  std::vector<InputRow> rows;
  double t = 0.0;
  for (;;) {
    InputRow row;
    row.t = t;
    row.field = random.uniform(0.0, ranges.max_field) * random.direction();
    if (!random.chance(ranges.stall)) {
      row.insertion_speed = random.chance(ranges.retraction) ? random.uniform(ranges.min_speed, 0.0)
                                                             : random.uniform(0.0, ranges.max_speed);
    }
    rows.push_back(row);
    if (t >= duration) break;
    double next = t + random.uniform(ranges.min_spacing, ranges.max_spacing);
    if (row.insertion_speed != 0.0 && random.chance(ranges.reversal)) {
      // A sudden reversal: the opposite speed (within the bounds) 10 ms later.
      InputRow reversed = row;
      reversed.t = t + 0.01;
      reversed.insertion_speed = row.insertion_speed > 0.0 ? -std::min(row.insertion_speed, -ranges.min_speed)
                                                           : std::min(-row.insertion_speed, ranges.max_speed);
      rows.push_back(reversed);
    }
    t = next;
  }
  return rows;
}

void write_inputs_csv(const std::vector<InputRow>& rows, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.string().c_str(), "w");
  if (f == nullptr) throw InputError(path.string(), "", "a writable inputs file");
  std::fprintf(f, "t,bx,by,bz,insertion_speed\n");
  for (const InputRow& r : rows) {
    std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g\n", r.t, r.field.x(), r.field.y(), r.field.z(), r.insertion_speed);
  }
  std::fclose(f);
}

}  // namespace mcrsim::soak
