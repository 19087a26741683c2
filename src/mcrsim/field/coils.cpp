#include "mcrsim/field/coils.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "mcrsim/field/dipole.hpp"
#include "mcrsim/field/elliptic.hpp"

namespace mcrsim {

namespace {

// Below this fraction of the radius from the axis, the closed forms lose digits to cancellation (error ~ eps / k^2,
// k^2 ~ 4 rho / a), so the axis series (truncation ~ (rho/a)^4) is used instead; 1e-3 balances the two near 1e-12.
constexpr double kAxisFraction = 1e-3;

// Forward-mode dual number carrying d/drho and d/dz, to differentiate the loop's closed form exactly.
struct Dual {
  double v = 0, dr = 0, dz = 0;
};
Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.dr + b.dr, a.dz + b.dz}; }
Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.dr - b.dr, a.dz - b.dz}; }
Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.dr * b.v + a.v * b.dr, a.dz * b.v + a.v * b.dz}; }
Dual operator*(double s, Dual a) { return {s * a.v, s * a.dr, s * a.dz}; }
Dual operator/(Dual a, Dual b) {
  const double inv = 1.0 / b.v;
  return {a.v * inv, (a.dr - a.v * inv * b.dr) * inv, (a.dz - a.v * inv * b.dz) * inv};
}
Dual sqrt(Dual a) {
  const double s = std::sqrt(a.v);
  return {s, 0.5 * a.dr / s, 0.5 * a.dz / s};
}
Dual chain(Dual a, double value, double derivative) { return {value, derivative * a.dr, derivative * a.dz}; }

// Cylindrical field components and their derivatives; br_over_rho is b_rho / rho (finite on the axis).
struct Cylindrical {
  double br = 0, bz = 0, dbr_dr = 0, dbr_dz = 0, dbz_dr = 0, dbz_dz = 0, br_over_rho = 0;
};

// Axis series of an axisymmetric harmonic field from the on-axis value b0(z) and its derivatives d1..d3.
Cylindrical axis_series(double rho, double b0, double d1, double d2, double d3) {
  Cylindrical c;
  const double r2 = rho * rho;
  c.bz = b0 - 0.25 * r2 * d2;
  c.br_over_rho = -0.5 * d1 + r2 * d3 / 16.0;
  c.br = rho * c.br_over_rho;
  c.dbz_dz = d1 - 0.25 * r2 * d3;
  c.dbz_dr = -0.5 * rho * d2;
  c.dbr_dz = c.dbz_dr;
  c.dbr_dr = -0.5 * d1 + 3.0 * r2 * d3 / 16.0;
  return c;
}

// One-turn loop, one ampere, radius a at the origin with axis z.
Cylindrical loop_cylindrical(double a, double rho, double z) {
  constexpr double mu0 = kVacuumPermeability;
  if (rho < kAxisFraction * a) {
    const double s = a * a + z * z;
    const double c = 0.5 * mu0 * a * a;
    const double b0 = c / (s * std::sqrt(s));
    const double d1 = -3.0 * c * z / (s * s * std::sqrt(s));
    const double d2 = 3.0 * c * (4.0 * z * z - a * a) / (s * s * s * std::sqrt(s));
    const double d3 = 15.0 * c * z * (3.0 * a * a - 4.0 * z * z) / (s * s * s * s * std::sqrt(s));
    return axis_series(rho, b0, d1, d2, d3);
  }
  const Dual r{rho, 1, 0};
  const Dual zz{z, 0, 1};
  const Dual s = Dual{a * a, 0, 0} + r * r + zz * zz;
  const Dual alpha2 = s - 2.0 * a * r;
  const Dual beta2 = s + 2.0 * a * r;
  const Dual beta = sqrt(beta2);
  const Dual m = 4.0 * a * r / beta2;  // k^2
  // The complementary modulus is alpha / beta exactly, which keeps full precision near the wire (k -> 1).
  const double kc = std::sqrt(alpha2.v) / beta.v;
  const double K = bulirsch_cel(kc, 1.0, 1.0, 1.0);
  const double E = bulirsch_cel(kc, 1.0, 1.0, kc * kc);
  const Dual Kd = chain(m, K, (E - (1.0 - m.v) * K) / (2.0 * m.v * (1.0 - m.v)));
  const Dual Ed = chain(m, E, (E - K) / (2.0 * m.v));
  const double C = mu0 / std::numbers::pi;
  const Dual br = C * zz * (s * Ed - alpha2 * Kd) / (2.0 * alpha2 * beta * r);
  const Dual bz = C * ((Dual{a * a, 0, 0} - r * r - zz * zz) * Ed + alpha2 * Kd) / (2.0 * alpha2 * beta);
  Cylindrical c;
  c.br = br.v;
  c.bz = bz.v;
  // Curl and divergence vanish in exact arithmetic; imposing them removes the cancellation error of the
  // closed form's rho-derivative near the axis.
  c.dbz_dz = bz.dz;
  c.dbr_dz = 0.5 * (br.dz + bz.dr);
  c.dbz_dr = c.dbr_dz;
  c.br_over_rho = br.v / rho;
  c.dbr_dr = -c.dbz_dz - c.br_over_rho;
  return c;
}

// Current sheet of radius a from z = -h to h, one turn per metre, one ampere (Derby & Olbert 2010). The z-derivative
// of a sheet is the difference of the loop fields at its two ends; curl and divergence give the rest.
Cylindrical sheet_cylindrical(double a, double h, double rho, double z) {
  constexpr double mu0 = kVacuumPermeability;
  const double zp = z + h;
  const double zm = z - h;
  if (rho < kAxisFraction * a) {
    // b0 = mu0/2 [f(z+h) - f(z-h)], f(x) = x / sqrt(x^2 + a^2).
    auto f = [a](double x, int order) {
      const double s = x * x + a * a;
      const double rs = std::sqrt(s);
      switch (order) {
        case 0:
          return x / rs;
        case 1:
          return a * a / (s * rs);
        case 2:
          return -3.0 * a * a * x / (s * s * rs);
        default:
          return 3.0 * a * a * (4.0 * x * x - a * a) / (s * s * s * rs);
      }
    };
    const double c = 0.5 * mu0;
    return axis_series(rho, c * (f(zp, 0) - f(zm, 0)), c * (f(zp, 1) - f(zm, 1)), c * (f(zp, 2) - f(zm, 2)),
                       c * (f(zp, 3) - f(zm, 3)));
  }
  const double B0 = mu0 / std::numbers::pi;
  const double gamma = (a - rho) / (a + rho);
  auto end_terms = [&](double ze, double& radial, double& axial) {
    const double d = std::sqrt(ze * ze + (rho + a) * (rho + a));
    const double alpha = a / d;
    const double beta = ze / d;
    const double kc = std::sqrt((ze * ze + (a - rho) * (a - rho))) / d;
    radial = alpha * bulirsch_cel(kc, 1.0, 1.0, -1.0);
    axial = beta * bulirsch_cel(kc, gamma * gamma, 1.0, gamma);
  };
  double rp = 0, ap = 0, rm = 0, am = 0;
  end_terms(zp, rp, ap);
  end_terms(zm, rm, am);
  Cylindrical c;
  c.br = B0 * (rp - rm);
  c.bz = B0 * a / (a + rho) * (ap - am);
  const Cylindrical front = loop_cylindrical(a, rho, zp);
  const Cylindrical back = loop_cylindrical(a, rho, zm);
  c.dbr_dz = front.br - back.br;
  c.dbz_dz = front.bz - back.bz;
  c.dbz_dr = c.dbr_dz;
  c.br_over_rho = c.br / rho;
  c.dbr_dr = -c.dbz_dz - c.br_over_rho;
  return c;
}

void to_cartesian(const Cylindrical& c, const Eigen::Vector3d& e_rho, const Eigen::Vector3d& e_z, double scale,
                  Eigen::Vector3d& b, Eigen::Matrix3d& gradient) {
  b = scale * (c.br * e_rho + c.bz * e_z);
  const Eigen::Matrix3d rr = e_rho * e_rho.transpose();
  const Eigen::Matrix3d zz = e_z * e_z.transpose();
  gradient = c.dbr_dr * rr + c.br_over_rho * (Eigen::Matrix3d::Identity() - rr - zz) +
             c.dbr_dz * (e_rho * e_z.transpose()) + c.dbz_dr * (e_z * e_rho.transpose()) + c.dbz_dz * zz;
  gradient *= scale;
}

}  // namespace

Eigen::Vector2d loop_field_cylindrical(double a, double rho, double z) {
  const Cylindrical c = loop_cylindrical(a, rho, z);
  return {c.br, c.bz};
}

Eigen::Vector2d sheet_field_cylindrical(double a, double h, double rho, double z) {
  const Cylindrical c = sheet_cylindrical(a, h, rho, z);
  return {c.br, c.bz};
}

void winding_field(const Winding& w, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) {
  const Eigen::Vector3d r = p - w.center;
  const double z = r.dot(w.axis);
  const Eigen::Vector3d radial = r - z * w.axis;
  const double rho = radial.norm();
  Eigen::Vector3d e_rho;
  if (rho > 0.0) {
    e_rho = radial / rho;
  } else {
    // On the axis the transverse field is isotropic, so any perpendicular direction gives the same result.
    e_rho = w.axis.unitOrthogonal();
  }
  if (w.length > 0.0) {
    const Cylindrical c = sheet_cylindrical(w.radius, 0.5 * w.length, rho, z);
    to_cartesian(c, e_rho, w.axis, w.core_gain * w.turns / w.length, b, gradient);
  } else {
    const Cylindrical c = loop_cylindrical(w.radius, rho, z);
    to_cartesian(c, e_rho, w.axis, w.core_gain * w.turns, b, gradient);
  }
}

CoilSystem::CoilSystem(std::string name, std::vector<Winding> coils, Eigen::VectorXd max_current,
                       WorkspaceBox workspace, Eigen::Vector3d center)
    : name_(std::move(name)),
      coils_(std::move(coils)),
      max_current_(std::move(max_current)),
      workspace_(workspace),
      center_(center) {
  if (max_current_.size() != static_cast<Eigen::Index>(coils_.size())) {
    max_current_ =
        Eigen::VectorXd::Constant(static_cast<Eigen::Index>(coils_.size()), std::numeric_limits<double>::infinity());
  }
}

void CoilSystem::coil_field(int coil, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const {
  winding_field(coils_[static_cast<std::size_t>(coil)], p, b, gradient);
}

std::string CoilSystem::describe() const {
  return name_ + " (" + std::to_string(coils_.size()) + " coils from geometry)";
}

CoilSystem CoilSystem::read(const YamlReader& reader) {
  std::vector<Winding> coils;
  std::vector<double> limits;
  for (const YamlReader& c : reader.sequence_of_maps("coils")) {
    Winding w;
    w.center = c.vector3("position");
    const Eigen::Vector3d axis = c.vector3("axis");
    if (axis.norm() < 1e-12) c.fail("axis", "expected a non-zero axis direction [x, y, z]");
    w.axis = axis.normalized();
    w.radius = c.number("radius", Range{1e-4, 10.0, "a coil radius in m, 1e-4 .. 10"});
    w.length = c.number("length", 0.0, Range{0.0, 10.0, "a coil length in m, 0 (a loop) .. 10"});
    w.turns = c.number("turns", 1.0, Range{1e-9, 1e7, "a number of turns > 0"});
    w.core_gain = c.number("core_gain", 1.0, Range{1e-9, 1e4, "a core gain > 0 (1 = air core)"});
    limits.push_back(c.number("max_current", std::numeric_limits<double>::infinity(),
                              Range{1e-9, std::numeric_limits<double>::infinity(), "a current limit in A > 0"}));
    c.finish();
    coils.push_back(w);
  }
  WorkspaceBox box;
  if (reader.has("workspace")) box = read_workspace_box(reader, "workspace");
  const Eigen::VectorXd max_current =
      Eigen::Map<const Eigen::VectorXd>(limits.data(), static_cast<Eigen::Index>(limits.size()));
  return CoilSystem("coils", std::move(coils), max_current, box);
}

namespace {
// A solenoid below the workspace aimed at p0 (the frame origin): its axis `tilt` from the vertical at `azimuth`, its
// front face `face_distance` from p0; the rest of the winding as given.
Winding aimed_at_p0(Winding w, double tilt, double azimuth, double face_distance) {
  w.axis = Eigen::Vector3d(-std::sin(tilt) * std::cos(azimuth), -std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
  w.center = -(face_distance + 0.5 * w.length) * w.axis;
  return w;
}

WorkspaceBox cube(double half_width) {
  WorkspaceBox box;
  box.min = Eigen::Vector3d::Constant(-half_width);
  box.max = Eigen::Vector3d::Constant(half_width);
  return box;
}
}  // namespace

CoilSystem default_three_coil_system() {
  // Axes at the magic angle from the vertical are mutually orthogonal (tan^2 = 2), so A(p0) is a multiple of an
  // orthogonal matrix: every field direction at p0 costs the same current.
  const double tilt = std::atan(std::sqrt(2.0));
  Winding w;
  w.radius = 0.1;
  w.length = 0.2;
  w.turns = 600;
  w.core_gain = 5.0;
  std::vector<Winding> coils;
  coils.reserve(3);
  for (int j = 0; j < 3; ++j) coils.push_back(aimed_at_p0(w, tilt, 2.0 * std::numbers::pi * j / 3.0, 0.2));
  return CoilSystem("default three-coil system", std::move(coils), Eigen::Vector3d::Constant(50.0), cube(0.1));
}

CoilSystem eight_coil_system() {
  Winding w;
  w.radius = 0.06;
  w.length = 0.15;
  w.turns = 500;
  w.core_gain = 5.0;
  std::vector<Winding> coils;
  coils.reserve(8);
  for (int ring = 0; ring < 2; ++ring) {
    const double tilt = (ring == 0 ? 35.0 : 80.0) * std::numbers::pi / 180.0;
    for (int j = 0; j < 4; ++j) {
      const double azimuth = std::numbers::pi / 2.0 * j + (ring == 0 ? 0.0 : std::numbers::pi / 4.0);
      coils.push_back(aimed_at_p0(w, tilt, azimuth, 0.2));
    }
  }
  return CoilSystem("eight-coil system", std::move(coils), Eigen::VectorXd::Constant(8, 30.0), cube(0.08));
}

CoilSystem builtin_coil_system(const std::string& name) {
  if (name == "eight_coil") return eight_coil_system();
  return default_three_coil_system();
}

}  // namespace mcrsim
