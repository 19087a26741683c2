#include "mcrsim/field/mpem.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "mcrsim/core/error.hpp"
#include "mcrsim/field/dipole.hpp"

namespace mcrsim {

bool WorkspaceBox::contains(const Eigen::Vector3d& p) const {
  return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
}

Eigen::Vector3d WorkspaceBox::center() const { return 0.5 * (min + max); }

std::string WorkspaceBox::describe() const {
  if (!bounded()) return {};
  std::string text;
  const char* axes = "xyz";
  for (int k = 0; k < 3; ++k) {
    char part[96];
    std::snprintf(part, sizeof part, "%s%c %.4g..%.4g m", k == 0 ? "" : ", ", axes[k], min[k], max[k]);
    text += part;
  }
  return text;
}

namespace {

// Plain Legendre polynomials with first and second derivatives, stepped up one degree at a time so that no array
// of any length is needed:  (n+1) P_{n+1} = (2n+1) u P_n - n P_{n-1},  P'_{n+1} = P'_{n-1} + (2n+1) P_n,
// P''_{n+1} = P''_{n-1} + (2n+1) P'_n.
struct Legendre {
  double u;
  int n = 1;
  double p = 0, dp = 1, ddp = 0;                 // degree n
  double p_prev = 1, dp_prev = 0, ddp_prev = 0;  // degree n - 1
  explicit Legendre(double cosine) : u(cosine), p(cosine) {}
  void next() {
    const double k = 2.0 * n + 1.0;
    const double p_next = (k * u * p - n * p_prev) / (n + 1.0);
    const double dp_next = dp_prev + k * p;
    const double ddp_next = ddp_prev + k * dp;
    p_prev = p;
    dp_prev = dp;
    ddp_prev = ddp;
    p = p_next;
    dp = dp_next;
    ddp = ddp_next;
    ++n;
  }
};

Eigen::Vector3d offset_from_source(const MpemSource& s, const Eigen::Vector3d& p) {
  Eigen::Vector3d r = p - s.position;
  if (r.squaredNorm() < 1e-24) r = 1e-12 * s.direction;
  return r;
}

}  // namespace

double mpem_potential(const MpemSource& source, const Eigen::Vector3d& p) {
  const Eigen::Vector3d r = offset_from_source(source, p);
  const double rho = r.norm();
  Legendre leg(r.dot(source.direction) / rho);
  const std::size_t order = std::max(source.interior.size(), source.exterior.size());
  double phi = 0.0;
  double rho_n = rho;                  // rho^n
  double rho_ext = 1.0 / (rho * rho);  // rho^-(n+1)
  for (std::size_t k = 0; k < order; ++k) {
    if (k < source.interior.size()) phi += source.interior[k] * rho_n * leg.p;
    if (k < source.exterior.size()) phi += source.exterior[k] * rho_ext * leg.p;
    rho_n *= rho;
    rho_ext /= rho;
    leg.next();
  }
  return phi;
}

void mpem_field(const MpemSource& source, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) {
  // Each term R(rho) P(u) has grad = alpha r^ + beta z and a Hessian made of grad alpha and grad beta, which are
  // combinations of r^ and w = (z - u r^) / rho (../shared/data/navion/README.md). Sum the scalar coefficients over
  // all terms first, then assemble the vectors once.
  const Eigen::Vector3d r = offset_from_source(source, p);
  if (source.interior.empty() && source.exterior.size() == 1) {
    // b_1 rho^-2 P_1(u) alone is a point dipole (all of Navion): the closed form is several times cheaper.
    dipole_field(source.exterior[0] * source.direction, r, b, gradient);
    return;
  }
  const double rho = r.norm();
  const Eigen::Vector3d rh = r / rho;
  const Eigen::Vector3d& z = source.direction;
  const double u = rh.dot(z);
  const Eigen::Vector3d w = (z - u * rh) / rho;

  double alpha = 0, beta = 0;       // grad phi = alpha r^ + beta z
  double alpha_r = 0, alpha_w = 0;  // grad alpha = alpha_r r^ + alpha_w w
  double beta_r = 0, beta_w = 0;    // grad beta  = beta_r r^ + beta_w w

  auto add_term = [&](double R, double dR, double ddR, const Legendre& leg) {
    const double R_rho = R / rho;
    const double dR_rho = dR / rho - R / (rho * rho);
    alpha += dR * leg.p - R_rho * u * leg.dp;
    beta += R_rho * leg.dp;
    alpha_r += ddR * leg.p - u * leg.dp * dR_rho;
    alpha_w += dR * leg.dp - R_rho * (u * leg.ddp + leg.dp);
    beta_r += dR_rho * leg.dp;
    beta_w += R_rho * leg.ddp;
  };

  Legendre leg(u);
  const std::size_t order = std::max(source.interior.size(), source.exterior.size());
  double rho_n = rho;                  // rho^n
  double rho_ext = 1.0 / (rho * rho);  // rho^-(n+1)
  for (std::size_t k = 0; k < order; ++k) {
    const double n = static_cast<double>(k + 1);
    if (k < source.interior.size() && source.interior[k] != 0.0) {
      const double a = source.interior[k];
      const double R = a * rho_n;
      add_term(R, n * R / rho, n * (n - 1.0) * R / (rho * rho), leg);
    }
    if (k < source.exterior.size() && source.exterior[k] != 0.0) {
      const double R = source.exterior[k] * rho_ext;
      add_term(R, -(n + 1.0) * R / rho, (n + 1.0) * (n + 2.0) * R / (rho * rho), leg);
    }
    rho_n *= rho;
    rho_ext /= rho;
    leg.next();
  }

  b = -(alpha * rh + beta * z);
  const Eigen::Vector3d grad_alpha = alpha_r * rh + alpha_w * w;
  const Eigen::Vector3d grad_beta = beta_r * rh + beta_w * w;
  Eigen::Matrix3d hessian = rh * grad_alpha.transpose() + z * grad_beta.transpose();
  hessian += (alpha / rho) * (Eigen::Matrix3d::Identity() - rh * rh.transpose());
  // The Hessian is symmetric in exact arithmetic; averaging removes the rounding asymmetry.
  gradient = -0.5 * (hessian + hessian.transpose());
}

void MpemCalibration::coil_field(int coil, const Eigen::Vector3d& p, Eigen::Vector3d& b,
                                 Eigen::Matrix3d& gradient) const {
  b.setZero();
  gradient.setZero();
  Eigen::Vector3d bs;
  Eigen::Matrix3d gs;
  for (const auto& s : coils[static_cast<std::size_t>(coil)].sources) {
    mpem_field(s, p, bs, gs);
    b += bs;
    gradient += gs;
  }
}

bool MpemCalibration::coil_gradient_derivative(int coil, const Eigen::Vector3d& p,
                                               std::array<Eigen::Matrix3d, 3>& gradient_derivative) const {
  // With an Offset background the caller's sum over coils would miss the background's derivative.
  if (!offsets.empty()) return false;
  const auto& sources = coils[static_cast<std::size_t>(coil)].sources;
  for (const auto& s : sources) {
    if (s.interior.size() > 1 || s.exterior.size() > 1) return false;
  }
  for (auto& d : gradient_derivative) d.setZero();
  Eigen::Vector3d b;
  Eigen::Matrix3d g;
  std::array<Eigen::Matrix3d, 3> d;
  for (const auto& s : sources) {
    if (s.exterior.empty()) continue;  // a_1 alone is a uniform field
    // b_1 rho^-2 P_1(u) is the potential of a dipole with mu0 m / (4 pi) = b_1 z.
    dipole_field(s.exterior[0] * s.direction, offset_from_source(s, p), b, g, &d);
    for (std::size_t k = 0; k < 3; ++k) gradient_derivative[k] += d[k];
  }
  return true;
}

void MpemCalibration::background_field(const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const {
  b.setZero();
  gradient.setZero();
  Eigen::Vector3d bs;
  Eigen::Matrix3d gs;
  for (const auto& c : offsets) {
    for (const auto& s : c.sources) {
      mpem_field(s, p, bs, gs);
      b += bs;
      gradient += gs;
    }
  }
}

std::string MpemCalibration::describe() const {
  return "mpem " + system_name + " (" + std::to_string(coils.size()) + " coils)";
}

// ---- reading ---------------------------------------------------------------------------------------------------

namespace {

std::vector<std::string> tag_list(const YamlReader& map, const std::string& key) {
  if (!map.has(key)) map.fail(key, "missing required key (expected a list of tags)");
  const YAML::Node n = map.node()[key];
  if (!n.IsSequence() || n.size() == 0) map.fail(key, "expected a non-empty list of tags");
  std::vector<std::string> tags;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsScalar()) map.fail(item, "expected a tag (text)");
    const std::string tag = n[i].Scalar();
    if (!seen.insert(tag).second) map.fail(item, "duplicate tag '" + tag + "'");
    tags.push_back(tag);
  }
  return tags;
}

std::vector<double> coefficients(const YamlReader& src, const std::string& key) {
  if (!src.has(key)) return {};
  const YAML::Node n = src.node()[key];
  std::vector<double> c;
  if (n.IsScalar()) {
    c.push_back(src.number(key));
  } else if (n.IsSequence()) {
    c = src.numbers(key);
    if (c.empty()) src.fail(key, "expected a non-empty list of coefficients (order 1, 2, ...) or ~");
  } else {
    src.fail(key, "expected a list of coefficients (order 1, 2, ...) or ~");
  }
  return c;
}

MpemSource read_source(const YamlReader& src, const std::string& tag) {
  MpemSource s;
  s.name = tag;
  s.interior = coefficients(src, "A_Coeff");
  s.exterior = coefficients(src, "B_Coeff");
  if (s.interior.empty() == s.exterior.empty()) {
    src.fail("", std::string("expected exactly one of A_Coeff / B_Coeff to be a coefficient list (the other ~), got ") +
                     (s.interior.empty() ? "neither" : "both"));
  }
  s.position = src.vector3("Source_Position");
  const Eigen::Vector3d d = src.vector3("Source_Direction");
  if (d.norm() < 1e-9) src.fail("Source_Direction", "expected a non-zero direction vector");
  s.direction = d.normalized();
  src.finish();
  return s;
}

}  // namespace

WorkspaceBox read_workspace_box(const YamlReader& reader, const std::string& key) {
  const std::string expected = "expected three [min, max] pairs for x, y, z in m";
  if (!reader.has(key)) reader.fail(key, "missing required key (" + expected + ")");
  const YAML::Node ws = reader.node()[key];
  if (!ws.IsSequence() || ws.size() != 3) reader.fail(key, expected);
  WorkspaceBox box;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    const YAML::Node pair = ws[i];
    if (!pair.IsSequence() || pair.size() != 2 || !pair[0].IsScalar() || !pair[1].IsScalar())
      reader.fail(item, expected);
    double lo = 0, hi = 0;
    try {
      lo = pair[0].as<double>();
      hi = pair[1].as<double>();
    } catch (const YAML::Exception&) {
      reader.fail(item, expected);
    }
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) reader.fail(item, expected + " with min <= max");
    const auto k = static_cast<Eigen::Index>(i);
    box.min[k] = lo;
    box.max[k] = hi;
  }
  return box;
}

MpemCalibration MpemCalibration::load(const std::string& path) { return read(YamlReader::load_file(path)); }

MpemCalibration MpemCalibration::read(const YamlReader& root) {
  MpemCalibration cal;
  cal.system_name = root.string("System_Name");

  cal.workspace = read_workspace_box(root, "Workspace_Dimensions");

  for (const std::string& coil_tag : tag_list(root, "Coil_List")) {
    const YamlReader coil_map = root.map(coil_tag);
    MpemCoil coil;
    coil.name = coil_tag;
    for (const std::string& src_tag : tag_list(coil_map, "Source_List")) {
      coil.sources.push_back(read_source(coil_map.map(src_tag), src_tag));
    }
    coil_map.finish();
    if (coil_tag.find("Offset") != std::string::npos) {
      cal.offsets.push_back(std::move(coil));
    } else {
      cal.coils.push_back(std::move(coil));
    }
  }
  if (cal.coils.empty()) root.fail("Coil_List", "expected at least one coil (a tag without 'Offset')");
  root.finish();
  return cal;
}

// ---- writing ---------------------------------------------------------------------------------------------------

namespace {
void emit_numbers(YAML::Emitter& out, const std::vector<double>& v) {
  out << YAML::BeginSeq;
  for (double x : v) out << x;
  out << YAML::EndSeq;
}
void emit_coil(YAML::Emitter& out, const MpemCoil& coil) {
  out << YAML::Key << coil.name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "Source_List" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : coil.sources) out << s.name;
  out << YAML::EndSeq;
  for (const auto& s : coil.sources) {
    out << YAML::Key << s.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "A_Coeff" << YAML::Value;
    if (s.interior.empty())
      out << YAML::Null;
    else
      emit_numbers(out, s.interior);
    out << YAML::Key << "B_Coeff" << YAML::Value;
    if (s.exterior.empty())
      out << YAML::Null;
    else
      emit_numbers(out, s.exterior);
    out << YAML::Key << "Source_Direction" << YAML::Value;
    emit_numbers(out, {s.direction.x(), s.direction.y(), s.direction.z()});
    out << YAML::Key << "Source_Position" << YAML::Value;
    emit_numbers(out, {s.position.x(), s.position.y(), s.position.z()});
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}
}  // namespace

std::string MpemCalibration::to_yaml() const {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "System_Name" << YAML::Value << system_name;
  out << YAML::Key << "Coil_List" << YAML::Value << YAML::BeginSeq;
  for (const auto& c : coils) out << c.name;
  for (const auto& c : offsets) out << c.name;
  out << YAML::EndSeq;
  for (const auto& c : coils) emit_coil(out, c);
  for (const auto& c : offsets) emit_coil(out, c);
  out << YAML::Key << "Workspace_Dimensions" << YAML::Value << YAML::BeginSeq;
  for (Eigen::Index k = 0; k < 3; ++k) {
    out << YAML::Flow << YAML::BeginSeq << workspace.min[k] << workspace.max[k] << YAML::EndSeq;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void MpemCalibration::save(const std::string& path) const {
  std::ofstream file(path);
  if (!file) throw InputError(path, "", "cannot write the file (does its folder exist?)");
  file << to_yaml();
  if (!file) throw InputError(path, "", "writing the file failed");
}

}  // namespace mcrsim
