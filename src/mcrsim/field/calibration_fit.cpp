#include "mcrsim/field/calibration_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/QR>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"

namespace mcrsim {

namespace {
std::string indexed(const char* prefix, std::size_t i) {
  std::string name(prefix);
  name += std::to_string(i);
  return name;
}
}  // namespace

std::vector<CalibrationMeasurement> read_measurements_csv(const std::string& path) {
  const NumericCsv table = read_numeric_csv(path, {.allow_empty_cells = true});  // unused cells may be empty
  std::vector<Eigen::Index> current_columns;
  while (table.has(indexed("i", current_columns.size()))) {
    current_columns.push_back(table.find(indexed("i", current_columns.size())));
  }
  if (current_columns.empty())
    throw InputError(path, "line 1 (header)", "expected current columns i0, i1, .. (A) in the header");
  const Eigen::Index cx = table.require("x", "measurement position x, m"), cy = table.require("y", "position y, m"),
                     cz = table.require("z", "position z, m");
  const Eigen::Index bx = table.require("bx", "measured field x, T"), by = table.require("by", "measured field y, T"),
                     bz = table.require("bz", "measured field z, T");
  std::vector<CalibrationMeasurement> data;
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    CalibrationMeasurement m;
    m.position = {table.at(r, cx), table.at(r, cy), table.at(r, cz)};
    m.field = {table.at(r, bx), table.at(r, by), table.at(r, bz)};
    m.currents.resize(static_cast<Eigen::Index>(current_columns.size()));
    for (std::size_t j = 0; j < current_columns.size(); ++j) {
      m.currents[static_cast<Eigen::Index>(j)] = table.at(r, current_columns[j]);
    }
    data.push_back(std::move(m));
  }
  if (data.empty()) throw InputError(path, "", "expected at least one measurement row");
  return data;
}

namespace {

// Least squares with unit-norm columns: the coefficients of different orders differ by many decades, which would
// otherwise look like rank deficiency to the decomposition.
Eigen::VectorXd scaled_least_squares(Eigen::MatrixXd D, const Eigen::VectorXd& y) {
  Eigen::VectorXd scale(D.cols());
  for (Eigen::Index c = 0; c < D.cols(); ++c) {
    scale[c] = D.col(c).norm();
    if (scale[c] > 0) D.col(c) /= scale[c];
  }
  Eigen::VectorXd x = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(D).solve(y);
  for (Eigen::Index c = 0; c < D.cols(); ++c) {
    if (scale[c] > 0) x[c] /= scale[c];
  }
  return x;
}

Eigen::VectorXd stacked_fields(const std::vector<CalibrationMeasurement>& data) {
  Eigen::VectorXd y(3 * static_cast<Eigen::Index>(data.size()));
  for (std::size_t r = 0; r < data.size(); ++r) y.segment<3>(3 * static_cast<Eigen::Index>(r)) = data[r].field;
  return y;
}

// The design matrix of the coefficients: column = field of one coefficient (unit value) times its coil current.
Eigen::MatrixXd design_matrix(const MpemCalibration& cal, const std::vector<CalibrationMeasurement>& data) {
  Eigen::Index columns = 0;
  for (const auto& coil : cal.coils)
    for (const auto& s : coil.sources) columns += static_cast<Eigen::Index>(s.interior.size() + s.exterior.size());
  Eigen::MatrixXd D(3 * static_cast<Eigen::Index>(data.size()), columns);
  Eigen::Index c = 0;
  Eigen::Vector3d b;
  Eigen::Matrix3d g;
  for (std::size_t j = 0; j < cal.coils.size(); ++j) {
    for (const auto& s : cal.coils[j].sources) {
      for (int kind = 0; kind < 2; ++kind) {
        const std::size_t count = kind == 0 ? s.interior.size() : s.exterior.size();
        for (std::size_t k = 0; k < count; ++k, ++c) {
          MpemSource unit = s;
          unit.interior.assign(s.interior.size(), 0.0);
          unit.exterior.assign(s.exterior.size(), 0.0);
          (kind == 0 ? unit.interior : unit.exterior)[k] = 1.0;
          for (std::size_t r = 0; r < data.size(); ++r) {
            mpem_field(unit, data[r].position, b, g);
            D.block<3, 1>(3 * static_cast<Eigen::Index>(r), c) = data[r].currents[static_cast<Eigen::Index>(j)] * b;
          }
        }
      }
    }
  }
  return D;
}

void assign_coefficients(MpemCalibration& cal, const Eigen::VectorXd& x) {
  Eigen::Index c = 0;
  for (auto& coil : cal.coils) {
    for (auto& s : coil.sources) {
      for (auto& a : s.interior) a = x[c++];
      for (auto& b : s.exterior) b = x[c++];
    }
  }
}

double rms(const Eigen::VectorXd& r) { return std::sqrt(r.squaredNorm() / static_cast<double>(r.size())); }

// Geometry of all sources as one parameter vector: position (3) and direction (3, normalised when used) each.
Eigen::VectorXd pack_geometry(const MpemCalibration& cal) {
  std::vector<double> v;
  for (const auto& coil : cal.coils)
    for (const auto& s : coil.sources)
      for (int k = 0; k < 3; ++k) v.push_back(s.position[k]), v.push_back(s.direction[k]);
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void unpack_geometry(MpemCalibration& cal, const double* x) {
  std::size_t i = 0;
  for (auto& coil : cal.coils) {
    for (auto& s : coil.sources) {
      for (int k = 0; k < 3; ++k) {
        s.position[k] = x[i++];
        s.direction[k] = x[i++];
      }
      const double n = s.direction.norm();
      s.direction = n > 0 ? Eigen::Vector3d(s.direction / n) : Eigen::Vector3d::UnitZ();
    }
  }
}

// Variable projection: the residual of the best coefficients for a geometry.
struct ProjectedResidual {
  const std::vector<CalibrationMeasurement>* data;
  const Eigen::VectorXd* y;
  MpemCalibration shape;
  bool operator()(double const* const* parameters, double* residuals) const {
    MpemCalibration cal = shape;
    unpack_geometry(cal, parameters[0]);
    const Eigen::MatrixXd D = design_matrix(cal, *data);
    const Eigen::VectorXd r = D * scaled_least_squares(D, *y) - *y;
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    return r.allFinite();
  }
};

// Dipole-per-coil start: for fixed positions the moments (direction and strength) are linear, so a coordinate
// search over candidate positions on shells around the measured volume needs only linear solves.
MpemCalibration initial_geometry(const std::vector<CalibrationMeasurement>& data, int coils) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& m : data) centroid += m.position;
  centroid /= static_cast<double>(data.size());
  double extent = 0;
  for (const auto& m : data) extent = std::max(extent, (m.position - centroid).norm());
  extent = std::max(extent, 1e-3);
  std::vector<Eigen::Vector3d> candidates;
  const int directions = 40;
  for (double radius : {2.0, 3.5}) {
    for (int i = 0; i < directions; ++i) {
      const double z = 1 - 2 * (i + 0.5) / directions;
      const double phi = i * std::numbers::pi * (3 - std::sqrt(5.0));
      const double s = std::sqrt(1 - z * z);
      candidates.emplace_back(centroid + radius * extent * Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), z));
    }
  }
  const Eigen::VectorXd y = stacked_fields(data);
  const auto rows = static_cast<Eigen::Index>(3 * data.size());
  auto moments_for = [&](const std::vector<std::size_t>& chosen, double& error) {
    Eigen::MatrixXd D(rows, 3 * coils);
    for (int j = 0; j < coils; ++j) {
      for (std::size_t r = 0; r < data.size(); ++r) {
        const Eigen::Vector3d d = data[r].position - candidates[chosen[static_cast<std::size_t>(j)]];
        const double rho = d.norm();
        const Eigen::Vector3d u = d / rho;
        const Eigen::Matrix3d kernel = (3.0 * u * u.transpose() - Eigen::Matrix3d::Identity()) / (rho * rho * rho);
        D.block<3, 3>(3 * static_cast<Eigen::Index>(r), 3 * j) = data[r].currents[j] * kernel;
      }
    }
    const Eigen::VectorXd m = scaled_least_squares(D, y);
    error = (D * m - y).norm();
    return m;
  };
  std::vector<std::size_t> chosen(static_cast<std::size_t>(coils), 0);
  double error = 0;
  for (int sweep = 0; sweep < 2; ++sweep) {
    for (int j = 0; j < coils; ++j) {
      std::size_t best = chosen[static_cast<std::size_t>(j)];
      double best_error = 1e300;
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        chosen[static_cast<std::size_t>(j)] = c;
        moments_for(chosen, error);
        if (error < best_error) {
          best_error = error;
          best = c;
        }
      }
      chosen[static_cast<std::size_t>(j)] = best;
    }
  }
  const Eigen::VectorXd m = moments_for(chosen, error);
  MpemCalibration cal;
  for (int j = 0; j < coils; ++j) {
    MpemCoil coil;
    coil.name = indexed("Coil_", static_cast<std::size_t>(j));
    MpemSource s;
    s.position = candidates[chosen[static_cast<std::size_t>(j)]];
    const Eigen::Vector3d moment = m.segment<3>(3 * j);
    s.direction = moment.norm() > 0 ? Eigen::Vector3d(moment.normalized()) : Eigen::Vector3d::UnitZ();
    coil.sources.push_back(s);
    cal.coils.push_back(coil);
  }
  return cal;
}

}  // namespace

double fit_coefficients(MpemCalibration& geometry, const std::vector<CalibrationMeasurement>& data) {
  const Eigen::MatrixXd D = design_matrix(geometry, data);
  const Eigen::VectorXd y = stacked_fields(data);
  const Eigen::VectorXd x = scaled_least_squares(D, y);
  assign_coefficients(geometry, x);
  return rms(D * x - y);
}

CalibrationFitResult fit_calibration(const std::vector<CalibrationMeasurement>& data,
                                     const CalibrationFitOptions& options, const MpemCalibration* initial) {
  if (data.empty()) throw InputError("", "measurements", "expected at least one measurement");
  const auto coils = static_cast<int>(data.front().currents.size());
  for (const auto& m : data) {
    if (m.currents.size() != coils)
      throw InputError("", "measurements", "expected the same number of currents in every row");
  }
  const auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };

  MpemCalibration cal = initial ? *initial : initial_geometry(data, coils);
  if (cal.coil_count() != coils) {
    throw InputError("", "initial", "expected a calibration with " + std::to_string(coils) + " coils");
  }
  cal.system_name = options.system_name;
  cal.offsets.clear();
  // Sources the start geometry has are kept; extra ones start next to the first, slightly apart, so that the
  // solver can separate them.
  for (auto& coil : cal.coils) {
    const std::vector<MpemSource> given = coil.sources;
    const MpemSource& first = given.front();
    coil.sources.clear();
    for (int s = 0; s < options.sources_per_coil; ++s) {
      const auto index = static_cast<std::size_t>(s);
      MpemSource src = index < given.size() ? given[index] : first;
      if (index >= given.size()) src.position += 0.02 * s * first.direction.unitOrthogonal();
      src.name = indexed("Src_", index);
      src.interior.clear();
      src.exterior.assign(static_cast<std::size_t>(std::max(1, options.exterior_order)), 0.0);
      coil.sources.push_back(src);
    }
  }
  // The measured volume is the calibrated workspace.
  cal.workspace.min = data.front().position;
  cal.workspace.max = data.front().position;
  for (const auto& m : data) {
    cal.workspace.min = cal.workspace.min.cwiseMin(m.position);
    cal.workspace.max = cal.workspace.max.cwiseMax(m.position);
  }

  CalibrationFitResult result;
  double error = fit_coefficients(cal, data);
  char line[160];
  std::snprintf(line, sizeof line, "linear fit at the initial geometry: rms error %.3g T", error);
  log(line);

  if (options.refine_geometry) {
    const Eigen::VectorXd y = stacked_fields(data);
    Eigen::VectorXd x = pack_geometry(cal);
    auto* functor = new ProjectedResidual{&data, &y, cal};
    auto* cost = new ceres::DynamicNumericDiffCostFunction<ProjectedResidual, ceres::CENTRAL>(functor);
    cost->AddParameterBlock(static_cast<int>(x.size()));
    cost->SetNumResiduals(static_cast<int>(y.size()));
    ceres::Problem problem;
    problem.AddResidualBlock(cost, nullptr, x.data());
    ceres::Solver::Options solver;
    solver.max_num_iterations = options.max_iterations;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    solver.function_tolerance = 1e-12;
    solver.parameter_tolerance = 1e-12;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    result.iterations = static_cast<int>(summary.iterations.size());
    unpack_geometry(cal, x.data());
    error = fit_coefficients(cal, data);
    std::snprintf(line, sizeof line, "geometry refined in %d iterations: rms error %.3g T", result.iterations, error);
    log(line);
  }
  result.calibration = cal;
  result.rms_error = error;
  result.relative_rms_error = error / rms(stacked_fields(data));
  return result;
}

}  // namespace mcrsim
