#pragma once
// Fitting an MPEM calibration to measurements (the model-based calibration of the paper's ref. [28]): for fixed
// source positions and directions the field is linear in the expansion coefficients (linear least squares); the
// positions and directions are then refined by nonlinear least squares (Ceres, variable projection: the
// coefficients are re-solved exactly for every geometry the solver tries).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "mcrsim/field/mpem.hpp"

namespace mcrsim {

struct CalibrationMeasurement {
  Eigen::Vector3d position;  // m, calibration frame
  Eigen::VectorXd currents;  // A, one per coil
  Eigen::Vector3d field;     // T
};

// Columns x,y,z,i0..i{n-1},bx,by,bz (n from the header); errors name file, line and column.
std::vector<CalibrationMeasurement> read_measurements_csv(const std::string& path);

struct CalibrationFitOptions {
  int sources_per_coil = 1;
  int exterior_order = 3;       // B_Coeff length of every source
  bool refine_geometry = true;  // nonlinear refinement of positions and directions
  int max_iterations = 200;
  std::string system_name = "Fitted";
  // Progress lines (library code never prints); may be empty.
  std::function<void(const std::string&)> log;
};

struct CalibrationFitResult {
  MpemCalibration calibration;
  double rms_error = 0.0;           // T, over all field components of the measurements
  double relative_rms_error = 0.0;  // rms error / rms |b|
  int iterations = 0;               // nonlinear iterations
};

// Coefficients by linear least squares for the sources of `geometry` (positions, directions and coefficient
// counts are kept; the values are replaced). Returns the rms error (T).
double fit_coefficients(MpemCalibration& geometry, const std::vector<CalibrationMeasurement>& data);

// Full fit. Without `initial` the sources start as dipoles placed by a coarse search on shells around the
// measured volume; with it, its geometry is the start (its coefficient counts are replaced by the options').
CalibrationFitResult fit_calibration(const std::vector<CalibrationMeasurement>& data,
                                     const CalibrationFitOptions& options, const MpemCalibration* initial = nullptr);

}  // namespace mcrsim
