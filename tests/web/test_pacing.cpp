// Pacing to the wall clock (with the wall clock given, so without waiting) and the bounded send queue.
#include <gtest/gtest.h>

#include "pacer.hpp"
#include "send_queue.hpp"

namespace mcrsim::web {
namespace {

TEST(Pacer, RealTimeStepsFallDueAtTheirWallTime) {
  Pacer p(1.0);
  p.anchor(100.0, 0.0);
  const double dt = 0.02;
  EXPECT_FALSE(p.due(100.0, 0.0, dt));
  EXPECT_FALSE(p.due(100.019, 0.0, dt));
  EXPECT_TRUE(p.due(100.0201, 0.0, dt));
  EXPECT_DOUBLE_EQ(p.due_at(0.0, dt), 100.02);
  EXPECT_DOUBLE_EQ(p.due_at(0.5, dt), 100.52);
}

TEST(Pacer, SpeedFactorScalesTheWallTime) {
  Pacer p(1.0);
  p.set_factor(4.0, 10.0, 2.0);
  EXPECT_DOUBLE_EQ(p.due_at(2.0, 0.02), 10.005);
  EXPECT_FALSE(p.due(10.004, 2.0, 0.02));
  EXPECT_TRUE(p.due(10.0051, 2.0, 0.02));
  p.set_factor(0.0, 10.0, 2.0);  // as fast as possible: always due
  EXPECT_TRUE(p.due(10.0, 2.0, 0.02));
  EXPECT_TRUE(p.due(10.0, 1e6, 0.02));
}

TEST(Pacer, AMachineThatFallsBehindDoesNotRaceToCatchUp) {
  // 10 s behind with a lag allowance of 0.25 s: only about 0.25 s of steps are still due, not 10 s.
  Pacer p(1.0, 0.25);
  p.anchor(0.0, 0.0);
  const double dt = 0.02;
  double sim = 0.0;
  int due = 0;
  while (p.due(10.0, sim, dt) && due < 1000) {
    sim += dt;
    ++due;
  }
  EXPECT_GE(due, 12);
  EXPECT_LE(due, 14);
}

TEST(Pacer, AchievedRealTimeFactorOverTheWindow) {
  Pacer p;
  EXPECT_EQ(p.achieved(), 0.0);
  for (int i = 0; i <= 40; ++i) p.sample(0.05 * i, 0.025 * i, 1.0);  // half real time
  EXPECT_NEAR(p.achieved(), 0.5, 1e-12);
}

SharedText text(const std::string& s) { return std::make_shared<const std::string>(s); }

TEST(SendQueue, ASlowClientGetsTheLatestStatesOnly) {
  SendQueue q(2, 3);
  ASSERT_TRUE(q.push(text("scene"), false));
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(q.push(text("state " + std::to_string(i)), true));
  EXPECT_EQ(q.size(), 3u);  // bounded however many states came
  EXPECT_EQ(q.dropped(), 98u);
  EXPECT_EQ(*q.pop(), "scene");
  EXPECT_EQ(*q.pop(), "state 98");
  EXPECT_EQ(*q.pop(), "state 99");
  EXPECT_TRUE(q.empty());
}

TEST(SendQueue, OtherMessagesAreKeptButBounded) {
  SendQueue q(2, 3);
  EXPECT_TRUE(q.push(text("a"), false));
  EXPECT_TRUE(q.push(text("s"), true));
  EXPECT_TRUE(q.push(text("b"), false));
  EXPECT_TRUE(q.push(text("c"), false));
  EXPECT_FALSE(q.push(text("d"), false));  // the fourth: the client is too far behind
  EXPECT_EQ(*q.pop(), "a");
  EXPECT_EQ(*q.pop(), "s");
  EXPECT_TRUE(q.push(text("d"), false));
}

}  // namespace
}  // namespace mcrsim::web
