// The project's one parallel loop (core/parallel_for): every job once, results that do not depend on the
// thread count, the first error rethrown.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "mcrsim/core/error.hpp"
#include "mcrsim/core/parallel_for.hpp"
#include "mcrsim/core/thread_team.hpp"

namespace mcrsim {
namespace {

TEST(ParallelFor, RunsEveryJobOnceAndRethrowsTheFirstError) {
  std::vector<int> hits(50, 0);
  parallel_for(hits.size(), 3, [&](std::size_t k) { hits[k] += 1; });
  EXPECT_EQ(hits, std::vector<int>(50, 1));
  EXPECT_THROW(parallel_for(20, 2,
                            [](std::size_t k) {
                              if (k == 7) throw InputError("f", "k", "no 7");
                            }),
               InputError);
  int serial = 0;
  parallel_for(5, 1, [&](std::size_t k) { serial = serial * 10 + static_cast<int>(k); });
  EXPECT_EQ(serial, 1234);  // one thread: in order
}

TEST(ParallelFor, ResultsDoNotDependOnTheThreadCount) {
  // Jobs of very different cost, each writing only its own slot: the same bits with 1, 2 and 5 threads.
  auto run = [](int threads) {
    std::vector<double> out(40, 0.0);
    parallel_for(out.size(), threads, [&](std::size_t k) {
      double s = 0.0;
      for (std::size_t i = 0; i < 2000 * (k % 7 + 1); ++i) s += std::sin(static_cast<double>(i * (k + 1)));
      out[k] = s;
    });
    return out;
  };
  const std::vector<double> one = run(1);
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(5), one);
}

TEST(ParallelFor, NoJobStartsAfterTheFirstErrorOnOneThread) {
  std::atomic<int> started{0};
  EXPECT_THROW(parallel_for(10, 1,
                            [&](std::size_t k) {
                              ++started;
                              if (k == 3) throw std::runtime_error("stop");
                            }),
               std::runtime_error);
  EXPECT_EQ(started.load(), 4);
  parallel_for(0, 4, [](std::size_t) { FAIL() << "no job for count 0"; });
}

TEST(ThreadTeam, RepeatedLoopsRunEveryJobOnceWithTheSameResultsAsOneThread) {
  ThreadTeam team(2), alone(1);
  EXPECT_EQ(team.threads(), 2);
  for (int round = 0; round < 50; ++round) {
    std::vector<double> a(9, 0.0), b(9, 0.0);
    auto job = [&](std::vector<double>& out) {
      return [&out, round](std::size_t k) {
        for (int i = 0; i < 200 * (static_cast<int>(k) + 1); ++i) out[k] += std::cos(i * 0.001 * (round + 1));
      };
    };
    team.run(a.size(), job(a));
    alone.run(b.size(), job(b));
    EXPECT_EQ(a, b);
  }
  EXPECT_THROW(team.run(4,
                        [](std::size_t k) {
                          if (k == 2) throw InputError("f", "k", "no 2");
                        }),
               InputError);
  int serial = 0;
  alone.run(4, [&](std::size_t k) { serial = serial * 10 + static_cast<int>(k) + 1; });
  EXPECT_EQ(serial, 1234);
}

}  // namespace
}  // namespace mcrsim
