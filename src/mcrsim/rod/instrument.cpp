#include "mcrsim/rod/instrument.hpp"

#include <cmath>
#include <numbers>

namespace mcrsim {

namespace {
constexpr double kMu0 = 4e-7 * std::numbers::pi;  // vacuum permeability, T m / A (SI 2019: 1.25663706e-6)

double tube_area(double od, double id) { return std::numbers::pi * (od * od - id * id) / 4.0; }
double tube_second_moment(double od, double id) {
  return std::numbers::pi * (std::pow(od / 2.0, 4) - std::pow(id / 2.0, 4)) / 4.0;
}
}  // namespace

double magnet_moment(const MagnetSpec& m) {
  return m.remanence * tube_area(m.outer_diameter, m.inner_diameter) * m.length / kMu0;
}

double shear_coefficient(double od, double id, double nu) {
  const double r = od > 0.0 ? id / od : 0.0;
  const double r2 = r * r;
  const double s = (1.0 + r2) * (1.0 + r2);
  return 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * r2);
}

Rod discretize(const std::vector<SegmentSpec>& segments, const std::vector<MagnetSpec>& magnets) {
  Rod rod;
  rod.arc_length.push_back(0.0);
  std::vector<double> element_magnetization;
  for (const SegmentSpec& seg : segments) {
    const double area = tube_area(seg.outer_diameter, seg.inner_diameter);
    const double second_moment = tube_second_moment(seg.outer_diameter, seg.inner_diameter);
    const double shear_modulus = seg.young_modulus / (2.0 * (1.0 + seg.poisson_ratio));
    const double k = shear_coefficient(seg.outer_diameter, seg.inner_diameter, seg.poisson_ratio);
    ElementProperties p;
    p.rest_length = seg.length / seg.elements;
    p.bend_twist_stiffness = {shear_modulus * 2.0 * second_moment, seg.young_modulus * second_moment,
                              seg.young_modulus * second_moment};
    p.stretch_shear_stiffness = {seg.young_modulus * area, k * shear_modulus * area, k * shear_modulus * area};
    p.mass_per_length = seg.density * area;
    p.inertia_per_length = seg.density * Eigen::Vector3d(2.0 * second_moment, second_moment, second_moment);
    p.outer_radius = seg.outer_diameter / 2.0;
    for (int e = 0; e < seg.elements; ++e) {
      rod.elements.push_back(p);
      element_magnetization.push_back(seg.magnetization * area * p.rest_length);  // A m^2 per element
      rod.arc_length.push_back(rod.arc_length.back() + p.rest_length);
    }
  }

  const std::size_t nodes = rod.arc_length.size();
  rod.node_mass.assign(nodes, 0.0);
  rod.node_inertia.assign(nodes, Eigen::Vector3d::Zero());
  std::vector<double> node_magnetic_moment(nodes, 0.0);
  for (std::size_t e = 0; e < rod.elements.size(); ++e) {
    const ElementProperties& p = rod.elements[e];
    for (std::size_t n : {e, e + 1}) {
      rod.node_mass[n] += 0.5 * p.mass_per_length * p.rest_length;
      rod.node_inertia[n] += 0.5 * p.inertia_per_length * p.rest_length;
      node_magnetic_moment[n] += 0.5 * element_magnetization[e];
    }
  }

  const double total = rod.arc_length.back();
  for (const MagnetSpec& magnet : magnets) {
    const double s = total - magnet.at;  // arc length from the proximal end
    std::size_t nearest = 0;
    for (std::size_t n = 1; n < nodes; ++n) {
      if (std::abs(rod.arc_length[n] - s) < std::abs(rod.arc_length[nearest] - s)) nearest = n;
    }
    NodeDipole d;
    d.node = static_cast<int>(nearest);
    d.offset = Eigen::Vector3d(s - rod.arc_length[nearest], 0.0, 0.0);
    d.moment = magnet_moment(magnet) * magnet.direction.normalized();
    d.gradient_force = magnet.gradient_force;
    rod.dipoles.push_back(d);
    rod.node_mass[nearest] += magnet.density * tube_area(magnet.outer_diameter, magnet.inner_diameter) * magnet.length;
  }
  rod.magnet_dipoles = static_cast<int>(rod.dipoles.size());
  for (std::size_t n = 0; n < nodes; ++n) {
    if (node_magnetic_moment[n] != 0.0) {
      rod.dipoles.push_back(
          {static_cast<int>(n), Eigen::Vector3d::Zero(), Eigen::Vector3d(node_magnetic_moment[n], 0, 0), true});
    }
  }
  return rod;
}

}  // namespace mcrsim
