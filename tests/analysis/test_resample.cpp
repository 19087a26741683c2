// Binning and interpolation of resample_mean on series small enough to work out by hand.
#include <gtest/gtest.h>

#include <vector>

#include "mcrsim/analysis/resample.hpp"

namespace mcrsim::analysis {
namespace {

TEST(Resample, MeansPerLeftClosedBinAndInterpolatesEmptyBins) {
  // Bins of 10 ns: keys 3, 7 -> bin 0; 12 -> bin 1; none in bin 2; 30 (left edge), 38 -> bin 3.
  const std::vector<std::int64_t> keys{3, 7, 12, 30, 38};
  Eigen::MatrixXd values(5, 2);
  values << 1, 10,  //
      3, 30,        //
      5, 50,        //
      8, 80,        //
      10, 100;
  const BinnedSamples bins = resample_mean(keys, values, 10);
  EXPECT_EQ(bins.first_bin, 0);
  ASSERT_EQ(bins.bins(), 4);
  EXPECT_EQ(bins.sample_counts, (std::vector<int>{2, 1, 0, 2}));
  EXPECT_EQ(bins.means(0, 0), 2.0);
  EXPECT_EQ(bins.means(1, 0), 5.0);
  EXPECT_EQ(bins.means(2, 0), 7.0);  // halfway between 5 and 9
  EXPECT_EQ(bins.means(3, 0), 9.0);
  EXPECT_EQ(bins.means(0, 1), 20.0);
  EXPECT_EQ(bins.means(2, 1), 70.0);
  EXPECT_EQ(bins.means(3, 1), 90.0);
}

TEST(Resample, LongGapIsLinearInBinIndex) {
  const std::vector<std::int64_t> keys{0, 45};  // bins 0 and 4 of width 10
  Eigen::MatrixXd values(2, 1);
  values << 0.0, 8.0;
  const BinnedSamples bins = resample_mean(keys, values, 10);
  ASSERT_EQ(bins.bins(), 5);
  for (Eigen::Index b = 0; b < 5; ++b) EXPECT_EQ(bins.means(b, 0), 2.0 * static_cast<double>(b));
  EXPECT_EQ(bins.sample_counts, (std::vector<int>{1, 0, 0, 0, 1}));
}

TEST(Resample, BinsAreAlignedToWholeMultiplesOfTheWidth) {
  // 103 s on a 300 ms clock lies in the bin [102.9, 103.2) s, index 343; 124 s in [123.9, 124.2), 413.
  const std::vector<std::int64_t> keys{103'000'000'000, 124'000'000'000};
  Eigen::MatrixXd values(2, 1);
  values << 1.0, 2.0;
  const BinnedSamples bins = resample_mean(keys, values, 300'000'000);
  EXPECT_EQ(bins.first_bin, 343);
  EXPECT_EQ(bins.bin_start_ns(0), 102'900'000'000);
  EXPECT_EQ(bins.bins(), 413 - 343 + 1);
}

TEST(Resample, NegativeKeysFloorIntoTheBinBelow) {
  const std::vector<std::int64_t> keys{-1, 5};
  Eigen::MatrixXd values(2, 1);
  values << 4.0, 6.0;
  const BinnedSamples bins = resample_mean(keys, values, 10);
  EXPECT_EQ(bins.first_bin, -1);
  ASSERT_EQ(bins.bins(), 2);
  EXPECT_EQ(bins.means(0, 0), 4.0);
  EXPECT_EQ(bins.means(1, 0), 6.0);
}

TEST(Resample, KeysNeedNotBeSorted) {
  const std::vector<std::int64_t> keys{25, 1, 22};
  Eigen::MatrixXd values(3, 1);
  values << 3.0, 1.0, 5.0;
  const BinnedSamples bins = resample_mean(keys, values, 10);
  ASSERT_EQ(bins.bins(), 3);
  EXPECT_EQ(bins.means(0, 0), 1.0);
  EXPECT_EQ(bins.means(1, 0), 2.5);
  EXPECT_EQ(bins.means(2, 0), 4.0);
}

TEST(Resample, SecondsToNanosecondsLikePandas) {
  // Sample times are multiplied in double precision and truncated, as pandas 1.x converts a float column.
  EXPECT_EQ(sample_time_to_ns(100.8), 100'800'000'000);
  EXPECT_EQ(sample_time_to_ns(100.79999999999998), 100'799'999'999);
  EXPECT_EQ(sample_time_to_ns(1.0000000006), 1'000'000'000);
  // Times the user typed are rounded to the nearest nanosecond.
  EXPECT_EQ(given_time_to_ns(0.3), 300'000'000);
  EXPECT_EQ(given_time_to_ns(1.0000000006), 1'000'000'001);
}

}  // namespace
}  // namespace mcrsim::analysis
