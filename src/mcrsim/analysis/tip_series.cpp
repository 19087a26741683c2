#include "mcrsim/analysis/tip_series.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::analysis {
namespace {

struct ColumnSpec {
  const char* name;
  const char* what;
};

constexpr std::array<ColumnSpec, 4> kTrackedColumns{{
    {"t", "video time, s"},
    {"x", "tip x, m"},
    {"y", "tip y, m"},
    {"ang", "tip angle from +y towards +x, rad"},
}};
constexpr std::array<ColumnSpec, 8> kTopicDumpColumns{{
    {"%time", "message time, ns"},
    {"field.position.x", "tip x, m"},
    {"field.position.y", "tip y, m"},
    {"field.position.z", "tip z, m"},
    {"field.orientation.x", "tip quaternion x"},
    {"field.orientation.y", "tip quaternion y"},
    {"field.orientation.z", "tip quaternion z"},
    {"field.orientation.w", "tip quaternion w"},
}};
constexpr std::array<ColumnSpec, 8> kTipColumns{{
    {"t", "simulated time, s"},
    {"x", "tip x, m"},
    {"y", "tip y, m"},
    {"z", "tip z, m"},
    {"qx", "tip quaternion x"},
    {"qy", "tip quaternion y"},
    {"qz", "tip quaternion z"},
    {"qw", "tip quaternion w"},
}};

template <std::size_t N>
Eigen::MatrixXd gather(const NumericCsv& csv, const std::array<ColumnSpec, N>& columns) {
  Eigen::MatrixXd samples(csv.values.rows(), static_cast<Eigen::Index>(N));
  for (std::size_t i = 0; i < N; ++i) {
    samples.col(static_cast<Eigen::Index>(i)) = csv.values.col(csv.require(columns[i].name, columns[i].what));
  }
  return samples;
}

}  // namespace

std::string_view format_name(TipSeriesFormat format) {
  switch (format) {
    case TipSeriesFormat::tracked:
      return "tracked (t,x,y,ang)";
    case TipSeriesFormat::topic_dump:
      return "topic dump (%time,field.position.*,field.orientation.*)";
    case TipSeriesFormat::mcrsim_tip:
      return "mcrsim tip.csv (t,x,y,z,qx,qy,qz,qw)";
  }
  return "unknown";
}

PlanarTipPose planar_pose(TipSeriesFormat format, const Eigen::Ref<const Eigen::RowVectorXd>& row) {
  PlanarTipPose pose;
  pose.position = {row(tip_column::x), row(tip_column::y)};
  if (format == TipSeriesFormat::tracked) {
    pose.angle = row(tip_column::tracked_angle);
    return pose;
  }
  // A resampled quaternion is a mean of unit quaternions, hence not unit; normalising it is what the
  // reference's rotation library does before taking the matrix.
  const Eigen::Quaterniond q(row(tip_column::qw), row(tip_column::qx), row(tip_column::qy), row(tip_column::qz));
  const Eigen::Vector3d direction = q.normalized().toRotationMatrix().col(0);
  pose.angle = std::atan2(direction.x(), direction.y());
  return pose;
}

TipSeries parse_tip_series(std::string_view text, const std::string& source) {
  const NumericCsv csv = parse_numeric_csv(text, source);
  TipSeries series;
  series.source = source;
  if (csv.find("%time") >= 0) {
    series.format = TipSeriesFormat::topic_dump;
    series.samples = gather(csv, kTopicDumpColumns);
    series.samples.col(tip_column::time) *= 1e-9;
  } else if (csv.find("qw") >= 0 || csv.find("qx") >= 0) {
    series.format = TipSeriesFormat::mcrsim_tip;
    series.samples = gather(csv, kTipColumns);
  } else if (csv.find("ang") >= 0) {
    series.format = TipSeriesFormat::tracked;
    series.samples = gather(csv, kTrackedColumns);
  } else {
    throw InputError(source, "line 1 (header)",
                     "expected the header of a tracked tip file (t,x,y,ang), a topic dump "
                     "(%time,field.position.x,...,field.orientation.w) or an mcrsim tip.csv "
                     "(t,x,y,z,qx,qy,qz,qw)");
  }
  if (series.format != TipSeriesFormat::tracked) {
    for (Eigen::Index r = 0; r < series.samples.rows(); ++r) {
      auto q = series.samples.row(r).segment(tip_column::qx, 4);
      if (q.norm() < 1e-12) {
        throw InputError(source, "line " + std::to_string(csv.lines[static_cast<std::size_t>(r)]),
                         "expected a non-zero orientation quaternion");
      }
      // q and -q are the same rotation, but a bin averages components: keep each sample in the
      // hemisphere of the one before so that a sign flip cannot cancel a bin's mean.
      if (r > 0 && q.dot(series.samples.row(r - 1).segment(tip_column::qx, 4)) < 0.0) q = -q;
    }
  }
  return series;
}

TipSeries read_tip_series(const std::filesystem::path& path) {
  return parse_tip_series(read_text_file(path), path.string());
}

}  // namespace mcrsim::analysis
