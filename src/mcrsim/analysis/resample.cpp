#include "mcrsim/analysis/resample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mcrsim::analysis {
namespace {

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

}  // namespace

std::int64_t sample_time_to_ns(double seconds) { return static_cast<std::int64_t>(seconds * 1e9); }

std::int64_t given_time_to_ns(double seconds) { return std::llround(seconds * 1e9); }

BinnedSamples resample_mean(std::span<const std::int64_t> keys_ns, const Eigen::MatrixXd& values,
                            std::int64_t bin_width_ns) {
  if (bin_width_ns <= 0) throw std::invalid_argument("resample_mean: bin width must be positive");
  if (keys_ns.empty()) throw std::invalid_argument("resample_mean: no samples");
  if (static_cast<Eigen::Index>(keys_ns.size()) != values.rows()) {
    throw std::invalid_argument("resample_mean: one key per row of values is needed");
  }
  const auto [min_key, max_key] = std::minmax_element(keys_ns.begin(), keys_ns.end());
  BinnedSamples out;
  out.bin_width_ns = bin_width_ns;
  out.first_bin = floor_div(*min_key, bin_width_ns);
  const std::int64_t bin_count = floor_div(*max_key, bin_width_ns) - out.first_bin + 1;
  const auto bins = static_cast<Eigen::Index>(bin_count);

  // Compensated sums, as pandas' grouped mean uses, so long bins do not lose digits.
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(bins, values.cols());
  Eigen::MatrixXd compensation = Eigen::MatrixXd::Zero(bins, values.cols());
  out.sample_counts.assign(static_cast<std::size_t>(bin_count), 0);
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    const auto bin =
        static_cast<Eigen::Index>(floor_div(keys_ns[static_cast<std::size_t>(i)], bin_width_ns) - out.first_bin);
    ++out.sample_counts[static_cast<std::size_t>(bin)];
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      const double y = values(i, c) - compensation(bin, c);
      const double t = sum(bin, c) + y;
      compensation(bin, c) = (t - sum(bin, c)) - y;
      sum(bin, c) = t;
    }
  }

  out.means.resize(bins, values.cols());
  Eigen::Index previous_filled = -1;
  for (Eigen::Index b = 0; b < bins; ++b) {
    const int count = out.sample_counts[static_cast<std::size_t>(b)];
    if (count == 0) continue;
    out.means.row(b) = sum.row(b) / static_cast<double>(count);
    // The bins are equally spaced, so interpolating by bin index is interpolating in time.
    if (previous_filled >= 0 && b - previous_filled > 1) {
      const auto gap = static_cast<double>(b - previous_filled);
      for (Eigen::Index e = previous_filled + 1; e < b; ++e) {
        const double s = static_cast<double>(e - previous_filled) / gap;
        out.means.row(e) = out.means.row(previous_filled) + s * (out.means.row(b) - out.means.row(previous_filled));
      }
    }
    previous_filled = b;
  }
  return out;
}

}  // namespace mcrsim::analysis
