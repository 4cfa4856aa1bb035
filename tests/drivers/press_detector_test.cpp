#include "drivers/press_detector.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

namespace lippmann::drivers {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kDebounce = 30 * kMs;
constexpr std::int64_t kLong = 1000 * kMs;

TEST(PressDetector, ShortPressReportedOnDebouncedRelease) {
  PressDetector d(kDebounce, kLong);
  EXPECT_FALSE(d.on_edge(true, 100 * kMs));
  EXPECT_FALSE(d.poll(120 * kMs));  // not yet stable
  EXPECT_FALSE(d.poll(131 * kMs));  // stable pressed: nothing to report yet
  EXPECT_TRUE(d.pressed());
  EXPECT_FALSE(d.on_edge(false, 300 * kMs));
  EXPECT_FALSE(d.poll(310 * kMs));
  auto p = d.poll(330 * kMs);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, PressKind::Short);
  EXPECT_EQ(p->pressed_ns, 100 * kMs);
  EXPECT_EQ(p->duration_ns, 200 * kMs);
}

TEST(PressDetector, BouncesShorterThanDebounceAreIgnored) {
  PressDetector d(kDebounce, kLong);
  // A contact bouncing for 12 ms then settling pressed, then a release bounce.
  for (int i = 0; i < 6; ++i) EXPECT_FALSE(d.on_edge(i % 2 == 0, (100 + 2 * i) * kMs));
  EXPECT_FALSE(d.on_edge(true, 112 * kMs));
  EXPECT_FALSE(d.poll(150 * kMs));
  EXPECT_TRUE(d.pressed());
  EXPECT_FALSE(d.on_edge(false, 400 * kMs));
  EXPECT_FALSE(d.on_edge(true, 405 * kMs));  // bounce back: still pressed
  EXPECT_FALSE(d.poll(500 * kMs));
  EXPECT_TRUE(d.pressed());
}

TEST(PressDetector, GlitchShorterThanDebounceIsNoPress) {
  PressDetector d(kDebounce, kLong);
  d.on_edge(true, 100 * kMs);
  d.on_edge(false, 110 * kMs);
  EXPECT_FALSE(d.poll(1000 * kMs));
  EXPECT_FALSE(d.pressed());
}

TEST(PressDetector, LongPressReportedWhileHeldAndOnlyOnce) {
  PressDetector d(kDebounce, kLong);
  d.on_edge(true, 100 * kMs);
  d.poll(200 * kMs);
  ASSERT_TRUE(d.next_deadline_ns());
  EXPECT_EQ(*d.next_deadline_ns(), 1100 * kMs);
  EXPECT_FALSE(d.poll(1099 * kMs));
  auto p = d.poll(1100 * kMs);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, PressKind::Long);
  d.on_edge(false, 3000 * kMs);
  EXPECT_FALSE(d.poll(4000 * kMs));  // the release of a long press says nothing more
  EXPECT_FALSE(d.next_deadline_ns());
}

TEST(PressDetector, LongPressJudgedByEdgesWhenPolledLate) {
  PressDetector d(kDebounce, kLong);
  d.on_edge(true, 0);
  auto p = d.on_edge(false, 1500 * kMs);  // nobody polled in between: the release settles it
  EXPECT_FALSE(d.poll(2000 * kMs));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->kind, PressKind::Long);
  EXPECT_EQ(p->duration_ns, 1500 * kMs);
}

TEST(PressDetector, ButtonHeldAtStartIsNotAPress) {
  PressDetector d(kDebounce, kLong, /*initially_pressed=*/true);
  EXPECT_FALSE(d.poll(5000 * kMs));
  d.on_edge(false, 6000 * kMs);
  EXPECT_FALSE(d.poll(7000 * kMs));
}

TEST(PressDetector, RejectsLongNotAboveDebounce) {
  EXPECT_THROW(PressDetector(10 * kMs, 10 * kMs), std::invalid_argument);
}

// Clean presses (no bounce) of random lengths separated by random gaps, each
// longer than the debounce: every press is reported once, with the right kind.
RC_GTEST_PROP(PressDetectorProperty, CleanPressesAreEachReportedOnceWithTheirKind, ()) {
  PressDetector d(kDebounce, kLong);
  std::int64_t t = 0;
  const int n = *rc::gen::inRange(1, 20);
  int reported = 0;
  for (int i = 0; i < n; ++i) {
    t += *rc::gen::inRange<std::int64_t>(kDebounce + kMs, 3000 * kMs);
    const std::int64_t held = *rc::gen::inRange<std::int64_t>(kDebounce + kMs, 3000 * kMs);
    std::optional<Press> got;
    auto take = [&](std::optional<Press> p) {
      if (p) {
        RC_ASSERT(!got);
        got = p;
      }
    };
    take(d.on_edge(true, t));
    // Poll at random moments while held, as an event loop would.
    for (std::int64_t q = t + 5 * kMs; q < t + held; q += *rc::gen::inRange<std::int64_t>(kMs, 400 * kMs))
      take(d.poll(q));
    take(d.on_edge(false, t + held));
    t += held;
    take(d.poll(t + kDebounce));
    RC_ASSERT(got.has_value());
    RC_ASSERT(got->kind == (held >= kLong ? PressKind::Long : PressKind::Short));
    ++reported;
  }
  RC_ASSERT(reported == n);
}

}  // namespace
}  // namespace lippmann::drivers
