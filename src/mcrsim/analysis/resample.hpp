#pragma once
// Fixed-width time bins as pandas' `resample(...).mean().interpolate()` makes them, on an integer
// nanosecond clock: bin k covers [k·w, (k+1)·w) (left-closed, aligned to whole multiples of w from the
// clock's zero), bins run from the bin of the earliest key to the bin of the latest, each holds the mean
// of every column of its samples, and empty bins are filled by linear interpolation between the nearest
// filled bins on either side.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace mcrsim::analysis {

// Seconds to integer nanoseconds as pandas converts a float column with unit='s': multiply in double
// precision and truncate towards zero.
std::int64_t sample_time_to_ns(double seconds);
// A time the user gave (a window edge, a bin width): the nearest nanosecond.
std::int64_t given_time_to_ns(double seconds);

struct BinnedSamples {
  std::int64_t bin_width_ns = 0;
  std::int64_t first_bin = 0;      // bin index k of row 0 of `means`
  Eigen::MatrixXd means;           // one row per bin, one column per input column
  std::vector<int> sample_counts;  // samples that fell in each bin; 0 = interpolated

  Eigen::Index bins() const { return means.rows(); }
  // Start of a bin on the nanosecond clock.
  std::int64_t bin_start_ns(Eigen::Index bin) const { return (first_bin + bin) * bin_width_ns; }
};

// `keys_ns[i]` is the bin key of row i of `values` (any order). Needs at least one sample and a
// positive bin width; otherwise std::invalid_argument (callers validate user input first).
BinnedSamples resample_mean(std::span<const std::int64_t> keys_ns, const Eigen::MatrixXd& values,
                            std::int64_t bin_width_ns);

}  // namespace mcrsim::analysis
