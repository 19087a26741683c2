#include "mcrsim/field/field_grid.hpp"

namespace mcrsim {

std::vector<GridSample> sample_field_grid(const MagneticField& field, const Eigen::Vector3d& min,
                                          const Eigen::Vector3d& max, const std::array<int, 3>& counts) {
  std::vector<GridSample> out;
  if (counts[0] < 1 || counts[1] < 1 || counts[2] < 1) return out;
  out.reserve(static_cast<std::size_t>(counts[0]) * static_cast<std::size_t>(counts[1]) *
              static_cast<std::size_t>(counts[2]));
  auto coordinate = [&](int axis, int i) {
    const int n = counts[static_cast<std::size_t>(axis)];
    return n == 1 ? min[axis] : min[axis] + (max[axis] - min[axis]) * i / (n - 1.0);
  };
  for (int iz = 0; iz < counts[2]; ++iz) {
    for (int iy = 0; iy < counts[1]; ++iy) {
      for (int ix = 0; ix < counts[0]; ++ix) {
        const Eigen::Vector3d p(coordinate(0, ix), coordinate(1, iy), coordinate(2, iz));
        out.push_back({p, field.sample(p).b});
      }
    }
  }
  return out;
}

}  // namespace mcrsim
