#include "drivers/stereo_pairer.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cstdlib>

namespace lippmann::drivers {
namespace {

Frame at(std::int64_t t_ns, std::uint64_t seq = 0) {
  Frame f;
  f.timestamp_ns = t_ns;
  f.sequence = seq;
  return f;
}

constexpr std::int64_t kMs = 1'000'000;

TEST(StereoPairer, PairsFramesWithinSkewAndReportsIt) {
  StereoPairer p(5 * kMs);
  p.push_left(at(100 * kMs, 1));
  p.push_right(at(102 * kMs, 7));
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.sequence, 1u);
  EXPECT_EQ(pair->right.sequence, 7u);
  EXPECT_EQ(pair->skew_ns(), -2 * kMs);
  EXPECT_FALSE(p.pop());
  const auto s = p.stats();
  EXPECT_EQ(s.pairs, 1u);
  EXPECT_EQ(s.max_abs_skew_ns, 2 * kMs);
  EXPECT_EQ(s.median_abs_skew_ns, 2 * kMs);
}

TEST(StereoPairer, WaitsForTheOtherSide) {
  StereoPairer p(5 * kMs);
  p.push_left(at(100 * kMs));
  EXPECT_FALSE(p.pop());
  EXPECT_EQ(p.stats().dropped_left, 0u);
}

TEST(StereoPairer, DropsAFrameWhoseMateNeverCame) {
  StereoPairer p(5 * kMs);
  p.push_left(at(100 * kMs, 1));
  p.push_left(at(133 * kMs, 2));
  p.push_right(at(134 * kMs, 2));  // the right frame for t=100 was lost
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.sequence, 2u);
  EXPECT_EQ(p.stats().dropped_left, 1u);
  EXPECT_EQ(p.stats().dropped_right, 0u);
}

TEST(StereoPairer, PrefersTheCloserOfTwoCandidates) {
  StereoPairer p(20 * kMs);
  p.push_left(at(100 * kMs, 1));
  p.push_left(at(115 * kMs, 2));
  p.push_right(at(114 * kMs, 9));
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.sequence, 2u);
  EXPECT_EQ(p.stats().dropped_left, 1u);
}

TEST(StereoPairer, BoundsTheQueueOfAStalledSide) {
  StereoPairer p(5 * kMs, 4);
  for (int i = 0; i < 10; ++i) p.push_left(at(std::int64_t(i) * 33 * kMs));
  EXPECT_FALSE(p.pop());
  EXPECT_EQ(p.stats().dropped_left, 6u);
}

TEST(StereoPairer, TimestampGoingBackDropsTheQueue) {
  StereoPairer p(5 * kMs);
  p.push_left(at(500 * kMs));
  p.push_left(at(10 * kMs));  // camera reopened: its clock origin is not ours to trust
  p.push_right(at(11 * kMs));
  auto pair = p.pop();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.timestamp_ns, 10 * kMs);
  EXPECT_EQ(p.stats().dropped_left, 1u);
}

TEST(StereoPairer, PopNewestSkipsOlderPairs) {
  StereoPairer p(5 * kMs);
  for (int i = 0; i < 3; ++i) {
    p.push_left(at(std::int64_t(i) * 33 * kMs, static_cast<std::uint64_t>(i)));
    p.push_right(at(std::int64_t(i) * 33 * kMs + kMs, static_cast<std::uint64_t>(i)));
  }
  std::uint64_t superseded = 0;
  auto pair = p.pop_newest(&superseded);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.sequence, 2u);
  EXPECT_EQ(superseded, 2u);
}

TEST(StereoPairer, RejectsNegativeSkew) {
  EXPECT_THROW(StereoPairer(-1), std::invalid_argument);
}

// Two cameras at the same rate with jitter and random losses: every pair is
// within the skew, pairs only frames of the same capture instant, and every
// frame is paired or counted as dropped.
RC_GTEST_PROP(StereoPairerProperty, PairsOnlyMatesAndAccountsForEveryFrame, ()) {
  const int n = *rc::gen::inRange(1, 200);
  const std::int64_t period = 33 * kMs;
  const std::int64_t skew = 4 * kMs;
  StereoPairer p(skew, 64);
  std::uint64_t pushed_left = 0, pushed_right = 0, paired = 0;
  for (int i = 0; i < n; ++i) {
    const std::int64_t base = i * period;
    const auto seq = static_cast<std::uint64_t>(i);
    if (*rc::gen::inRange(0, 10) != 0) {
      p.push_left(at(base + *rc::gen::inRange<std::int64_t>(-2 * kMs, 2 * kMs), seq));
      ++pushed_left;
    }
    if (*rc::gen::inRange(0, 10) != 0) {
      p.push_right(at(base + *rc::gen::inRange<std::int64_t>(-2 * kMs, 2 * kMs), seq));
      ++pushed_right;
    }
    while (auto pair = p.pop()) {
      RC_ASSERT(std::llabs(pair->skew_ns()) <= skew);
      RC_ASSERT(pair->left.sequence == pair->right.sequence);
      ++paired;
    }
  }
  const auto s = p.stats();
  RC_ASSERT(s.pairs == paired);
  // What is neither paired nor dropped is still waiting, and only on one side
  // (with frames on both sides, pop() pairs or drops until one side is empty).
  RC_ASSERT(pushed_left >= paired + s.dropped_left);
  RC_ASSERT(pushed_right >= paired + s.dropped_right);
  const std::uint64_t waiting_l = pushed_left - paired - s.dropped_left;
  const std::uint64_t waiting_r = pushed_right - paired - s.dropped_right;
  RC_ASSERT(waiting_l == 0u || waiting_r == 0u);
}

}  // namespace
}  // namespace lippmann::drivers
