#include "mcrsim/sim/inputs.hpp"

#include <algorithm>
#include <string>

#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim {

InputSchedule InputSchedule::constant(const Eigen::Vector3d& field) {
  InputSchedule s;
  s.times_ = {0.0};
  s.fields_ = {field};
  s.speeds_ = {0.0};
  return s;
}

InputSchedule InputSchedule::from_fields(std::vector<double> times, std::vector<Eigen::Vector3d> fields) {
  InputSchedule s;
  s.speeds_.assign(times.size(), 0.0);
  s.times_ = std::move(times);
  s.fields_ = std::move(fields);
  return s;
}

InputSchedule InputSchedule::load(const std::filesystem::path& path) {
  const NumericCsv csv = read_numeric_csv(path);
  const auto t = csv.require("t", "time in seconds");
  const auto bx = csv.require("bx", "desired field x in tesla");
  const auto by = csv.require("by", "desired field y in tesla");
  const auto bz = csv.require("bz", "desired field z in tesla");
  const auto speed = csv.find("insertion_speed");
  const auto insertion = csv.find("insertion");
  if (csv.values.rows() == 0) throw InputError(path.string(), "", "expected at least one row of inputs");
  // Optional groups of columns, each all or nothing.
  const auto group = [&](const std::vector<std::string>& names, const std::string& what) {
    std::vector<Eigen::Index> columns;
    for (const std::string& n : names) {
      if (const auto c = csv.find(n); c >= 0) columns.push_back(c);
    }
    if (!columns.empty() && columns.size() != names.size()) {
      std::string all;
      for (const std::string& n : names) all += (all.empty() ? "" : ",") + n;
      throw InputError(path.string(), "columns " + all, "expected all of the " + what + " columns or none");
    }
    return columns;
  };
  const std::vector<Eigen::Index> gradient =
      group({"gxx", "gxy", "gxz", "gyy", "gyz"}, "gradient (T/m: dBx/dx dBx/dy dBx/dz dBy/dy dBy/dz)");
  const std::vector<Eigen::Index> force = group({"fx", "fy", "fz"}, "force on the distal magnet (N)");
  if (!gradient.empty() && !force.empty()) {
    throw InputError(path.string(), "columns gxx.. and fx..",
                     "expected either a gradient or a force on the magnet to command, not both");
  }
  InputSchedule s;
  s.source_ = path;
  for (Eigen::Index r = 0; r < csv.values.rows(); ++r) {
    const std::string where = "line " + std::to_string(csv.lines[static_cast<std::size_t>(r)]);
    const double time = csv.values(r, t);
    if (!s.times_.empty() && time <= s.times_.back()) {
      throw InputError(path.string(), where + ", column t", "expected times that increase from row to row");
    }
    const Eigen::Vector3d b(csv.values(r, bx), csv.values(r, by), csv.values(r, bz));
    if (b.norm() > 1.0) {
      throw InputError(path.string(), where + ", columns bx,by,bz",
                       "expected a field in tesla below 1 T (SI units: 0.02 for 20 mT)");
    }
    const double v = speed >= 0 ? csv.values(r, speed) : 0.0;
    if (std::abs(v) > 1.0) {
      throw InputError(path.string(), where + ", column insertion_speed", "expected a speed in m/s below 1");
    }
    s.times_.push_back(time);
    s.fields_.push_back(b);
    s.speeds_.push_back(v);
    if (insertion >= 0) {
      const double l = csv.values(r, insertion);
      if (l < 0.0 || l > 10.0) {
        throw InputError(path.string(), where + ", column insertion", "expected an inserted length in metres, 0 .. 10");
      }
      s.insertions_.push_back(l);
    }
    if (!gradient.empty()) {
      PackedGradient g;
      for (std::size_t k = 0; k < 5; ++k) g[static_cast<Eigen::Index>(k)] = csv.values(r, gradient[k]);
      if (!(g.cwiseAbs().maxCoeff() <= 20.0)) {
        throw InputError(path.string(), where + ", columns gxx,gxy,gxz,gyy,gyz",
                         "expected gradient components in T/m within +-20 (SI units: 0.5 for 500 mT/m)");
      }
      s.gradients_.push_back(g);
    }
    if (!force.empty()) {
      const Eigen::Vector3d f(csv.values(r, force[0]), csv.values(r, force[1]), csv.values(r, force[2]));
      if (!(f.norm() <= 1.0)) {
        throw InputError(path.string(), where + ", columns fx,fy,fz",
                         "expected a force on the magnet in newtons below 1 N (SI units: 0.001 for 1 mN)");
      }
      s.forces_.push_back(f);
    }
  }
  return s;
}

InputSample InputSchedule::at(double t) const {
  InputSample out;
  const auto upper = std::upper_bound(times_.begin(), times_.end(), t);
  if (upper == times_.begin() || upper == times_.end()) {
    const std::size_t i = upper == times_.begin() ? 0 : times_.size() - 1;
    out.field = fields_[i];
    out.insertion_speed = speeds_[i];
    if (!insertions_.empty()) out.insertion = insertions_[i];
    if (!gradients_.empty()) out.gradient = gradients_[i];
    if (!forces_.empty()) out.force = forces_[i];
    return out;
  }
  const auto i = static_cast<std::size_t>(upper - times_.begin());
  const double w = (t - times_[i - 1]) / (times_[i] - times_[i - 1]);
  out.field = (1.0 - w) * fields_[i - 1] + w * fields_[i];
  out.insertion_speed = (1.0 - w) * speeds_[i - 1] + w * speeds_[i];
  if (!insertions_.empty()) out.insertion = (1.0 - w) * insertions_[i - 1] + w * insertions_[i];
  if (!gradients_.empty()) out.gradient = PackedGradient((1.0 - w) * gradients_[i - 1] + w * gradients_[i]);
  if (!forces_.empty()) out.force = Eigen::Vector3d((1.0 - w) * forces_[i - 1] + w * forces_[i]);
  return out;
}

}  // namespace mcrsim
