// One Euro filter: steadies a still point, follows a moving one, survives
// repeated timestamps, dropped frames and loss/reacquisition.

#include "vision/one_euro.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace lippmann::vision;

TEST(OneEuro, SteadiesJitterAtRest) {
  OneEuroFilter3 f;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1.0);  // 1 mm jitter
  double raw = 0, filtered = 0;
  int count = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 s{10 + n(rng), 400 + n(rng), 20 + n(rng)};
    const Vec3 out = f.filter(s, i / 30.0);
    if (i > 60) {
      raw += norm(s - Vec3{10, 400, 20});
      filtered += norm(out - Vec3{10, 400, 20});
      ++count;
    }
  }
  EXPECT_LT(filtered / count, 0.45 * raw / count);  // about 0.36 in theory at 30 fps
}

TEST(OneEuro, FollowsFastMotionWithSmallLag) {
  OneEuroFilter3 f;
  Vec3 out;
  for (int i = 0; i < 60; ++i) out = f.filter({300.0 * i / 30.0, 400, 0}, i / 30.0);  // 300 mm/s
  EXPECT_LT(std::abs(out.x - 300.0 * 59 / 30.0), 25.0);
}

TEST(OneEuro, RepeatedTimestampChangesNothing) {
  OneEuroFilter3 f;
  f.filter({0, 0, 0}, 1.0);
  const Vec3 a = f.filter({10, 0, 0}, 1.1);
  const Vec3 b = f.filter({50, 50, 50}, 1.1);   // same time again
  const Vec3 c = f.filter({50, 50, 50}, 1.05);  // older
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.x, c.x);
  EXPECT_TRUE(finite(b));
}

TEST(OneEuro, DroppedFramesAndReacquisition) {
  OneEuroFilter3 f;
  f.filter({0, 0, 0}, 0.0);
  f.filter({1, 0, 0}, 1.0 / 30);
  const Vec3 after_drop = f.filter({3, 0, 0}, 5.0 / 30);  // three frames dropped: a longer step, still filtered
  EXPECT_GT(after_drop.x, 1.0);
  EXPECT_LT(after_drop.x, 3.0);
  const Vec3 reacquired = f.filter({200, 10, 0}, 2.0);  // gap > reset_after_s: starts afresh
  EXPECT_EQ(reacquired.x, 200);
  f.reset();
  EXPECT_FALSE(f.value().has_value());
  EXPECT_EQ(f.filter({5, 5, 5}, 2.01).x, 5);
  const Vec3 nan_in = f.filter({std::nan(""), 0, 0}, 2.05);
  EXPECT_EQ(nan_in.x, 5);
}
