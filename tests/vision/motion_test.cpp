// Time-correct tracking's pure parts (issue 21): a view's image motion that
// brings a tip to another instant, the tip estimators that predict it to the
// photon time, and the skew-compensated triangulation of a moving synthetic
// hand seen by two cameras at different instants. Hard cases: times that go
// backwards or jump, non-finite samples, a view with no history, a sudden
// stop; never a NaN.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "synth/hand.h"
#include "vision/tip_estimator.h"
#include "vision/tracker.h"
#include "vision/view_motion.h"

namespace lippmann::vision {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(ViewMotion, AConstantVelocityIsRecoveredAndATipBroughtForwardByIt) {
  ViewMotion m;
  EXPECT_FALSE(m.shift(0, 10 * kMs)) << "no history: the tip is used as it is";
  const Vec2 v{300, -120};  // px/s
  for (int i = 0; i < 5; ++i) m.observe(i * (33 * kMs), Vec2{100, 200} + (i * 0.033) * v);
  ASSERT_TRUE(m.velocity_px_s());
  EXPECT_NEAR(m.velocity_px_s()->x, 300, 1e-6);
  EXPECT_NEAR(m.velocity_px_s()->y, -120, 1e-6);
  const auto d = m.shift(5 * (33 * kMs), 5 * (33 * kMs) + 15 * kMs);  // a view 15 ms older than the pair's instant
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->x, 4.5, 1e-6);
  EXPECT_NEAR(d->y, -1.8, 1e-6);
  // Never further than max_shift_s.
  const auto far = m.shift(5 * (33 * kMs), 5 * (33 * kMs) + 1000 * kMs);
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->x, 300 * ViewMotionParams{}.max_shift_s, 1e-6);
}

TEST(ViewMotion, TheAccelerationModelFollowsACurveTheVelocityModelCannot) {
  ViewMotionParams p;
  p.model = ViewMotionParams::Model::acceleration;
  p.history = 5;
  ViewMotion quad(p);
  ViewMotionParams l;
  l.model = ViewMotionParams::Model::velocity;
  l.history = 5;
  ViewMotion line(l);
  auto x = [](double t) { return 100 + 200 * t + 0.5 * 4000 * t * t; };  // 4000 px/s^2
  for (int i = 0; i < 5; ++i) {
    const double t = i * 0.033;
    quad.observe(std::int64_t(t * 1e9), {x(t), 0});
    line.observe(std::int64_t(t * 1e9), {x(t), 0});
  }
  const double from = 4 * 0.033, to = from + 0.02;
  const double truth = x(to) - x(from);
  const auto dq = quad.shift(std::int64_t(from * 1e9), std::int64_t(to * 1e9));
  const auto dl = line.shift(std::int64_t(from * 1e9), std::int64_t(to * 1e9));
  ASSERT_TRUE(dq && dl);
  EXPECT_NEAR(dq->x, truth, 1e-6);
  EXPECT_GT(std::abs(dl->x - truth), 10 * std::abs(dq->x - truth) + 0.1);
}

TEST(ViewMotion, BackwardsTimesGapsAndNonFiniteTipsRestartOrAreIgnored) {
  ViewMotionParams line;
  line.model = ViewMotionParams::Model::velocity;
  ViewMotion m(line);
  m.observe(100 * kMs, {10, 10});
  m.observe(133 * kMs, {20, 10});
  EXPECT_EQ(m.samples(), 2u);
  m.observe(50 * kMs, {30, 10});  // a driver restarted: its clock went back
  EXPECT_EQ(m.samples(), 1u);
  EXPECT_FALSE(m.shift(50 * kMs, 60 * kMs));
  m.observe(83 * kMs, {40, 10});
  EXPECT_EQ(m.samples(), 2u);
  m.observe(2000 * kMs, {50, 10});  // the hand was gone for two seconds
  EXPECT_EQ(m.samples(), 1u);
  m.observe(2033 * kMs, {std::nan(""), 10});
  EXPECT_EQ(m.samples(), 1u);
  m.observe(2033 * kMs, {51, 10});
  // A history that is too old for the instant asked: none.
  EXPECT_TRUE(m.shift(2033 * kMs, 2040 * kMs));
  EXPECT_FALSE(m.shift(3000 * kMs, 3010 * kMs));
  ViewMotionParams off;
  off.model = ViewMotionParams::Model::off;
  ViewMotion o(off);
  o.observe(0, {0, 0});
  o.observe(33 * kMs, {10, 0});
  EXPECT_FALSE(o.shift(33 * kMs, 40 * kMs));
}

TEST(ViewMotion, OnACurveTheTipSeenNowWithTheTwoBeforeBringsItWhereItWillBe) {
  // A tip on a circle of 40 px at 2 turns a second (the image of a 25 mm
  // circle at 313 mm/s), seen at 30 fps, brought 15 ms forward.
  auto circle = [](double t) {
    const double w = 4 * kPi;
    return Vec2{320 + 40 * std::cos(w * t), 240 + 40 * std::sin(w * t)};
  };
  ViewMotion parabola, line4([] {
    ViewMotionParams p;
    p.model = ViewMotionParams::Model::velocity;
    p.history = 4;
    return p;
  }());
  double err_now = 0, err_history = 0, err_none = 0;
  int n = 0;
  for (int i = 0; i < 60; ++i) {
    const double t = i / 30.0, to = t + 0.015;
    const auto t_ns = std::int64_t(t * 1e9), to_ns = std::int64_t(to * 1e9);
    const Vec2 seen = circle(t), truth = circle(to);
    const auto with_now = parabola.shift(t_ns, seen, to_ns);
    const auto history_only = line4.shift(t_ns, to_ns);
    if (i == 0) {
      EXPECT_FALSE(with_now) << "no history: as it is";
    }
    if (i >= 4) {
      ASSERT_TRUE(with_now && history_only) << i;
      err_now += norm(seen + *with_now - truth);
      err_history += norm(seen + *history_only - truth);
      err_none += norm(seen - truth);
      ++n;
    }
    parabola.observe(t_ns, seen);
    line4.observe(t_ns, seen);
  }
  EXPECT_LT(err_now / n, 0.15 * err_none / n) << "the parabola through the tip seen now and the two before";
  EXPECT_LT(err_now / n, 0.25 * err_history / n) << "a line through the four tips before lags the curve";
  // A seen tip that is not finite, or not after the history: as it is.
  EXPECT_FALSE(parabola.shift(std::int64_t(2.0 * 1e9), Vec2{std::nan(""), 0}, std::int64_t(2.015 * 1e9)));
  EXPECT_FALSE(parabola.shift(std::int64_t(1.0 * 1e9), circle(1.0), std::int64_t(1.015 * 1e9)));
}

/// A tip at 30 fps on a path, with noise, fed to `e`; returns the errors of
/// its predictions `horizon` ahead, after the first second.
template <class Path>
std::vector<double> prediction_errors(TipEstimator& e, Path path, double horizon_s, double noise_mm,
                                      double seconds = 6) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, noise_mm);
  std::vector<double> errors;
  for (int i = 0; i < int(seconds * 30); ++i) {
    const double t = i / 30.0;
    e.update(path(t) + Vec3{n(rng), n(rng), n(rng)}, std::int64_t(t * 1e9));
    const std::optional<Vec3> p = e.predict(std::int64_t((t + horizon_s) * 1e9));
    EXPECT_TRUE(p && finite(*p));
    if (t >= 1 && p) errors.push_back(norm(*p - path(t + horizon_s)));
  }
  return errors;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(TipEstimator, APredictionToThePhotonTimeIsWhereAFastFingerWillBeNotWhereItWas) {
  // 313 mm/s on a 25 mm circle (issue 21's case), 30 ms ahead.
  auto circle = [](double t) {
    const double w = 313.0 / 25;
    return Vec3{25 * std::cos(w * t), 25 * std::sin(w * t), 18};
  };
  TipEstimatorParams p;
  p.kind = TipEstimatorParams::Kind::one_euro;
  auto none = make_tip_estimator(p);
  p.kind = TipEstimatorParams::Kind::gated;
  auto gated = make_tip_estimator(p);
  const double lag = median(prediction_errors(*none, circle, 0.03, 0.2));
  const double predicted = median(prediction_errors(*gated, circle, 0.03, 0.2));
  EXPECT_GT(lag, 8) << "the filter alone trails the finger";
  EXPECT_LT(predicted, 3) << "the gated estimator predicts it";
}

TEST(TipEstimator, AStillFingerStaysStillAndAPredictionNeverLeavesTheHorizon) {
  for (auto kind : {TipEstimatorParams::Kind::one_euro, TipEstimatorParams::Kind::one_euro_predict,
                    TipEstimatorParams::Kind::kalman, TipEstimatorParams::Kind::gated}) {
    TipEstimatorParams p;
    p.kind = kind;
    auto e = make_tip_estimator(p);
    EXPECT_FALSE(e->predict(0)) << "nothing before the first sample";
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 0.5);
    std::optional<Vec3> prev;
    std::vector<double> steps;
    for (int i = 0; i < 150; ++i) {
      const std::int64_t t = i * (33 * kMs);
      e->update(Vec3{n(rng), n(rng), 18 + 2 * n(rng)}, t);
      const auto q = e->predict(t + 40 * kMs);
      ASSERT_TRUE(q && finite(*q));
      if (prev && i > 30) steps.push_back(norm(*q - *prev));
      prev = q;
    }
    std::sort(steps.begin(), steps.end());
    const double p90 = steps[steps.size() * 9 / 10];
    if (kind == TipEstimatorParams::Kind::gated || kind == TipEstimatorParams::Kind::one_euro) {
      EXPECT_LT(p90, 0.3) << to_string(kind) << ": a still finger's image shivers";
    }
    // A horizon far beyond max_horizon_s is clamped to it.
    const auto a = e->predict(150 * (33 * kMs) + 1000 * kMs), b = e->predict(150 * (33 * kMs) + 100000 * kMs);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(*a, *b) << to_string(kind);
  }
}

TEST(TipEstimator, HardCasesGiveAFiniteAnswer) {
  TipEstimatorParams p;
  auto e = make_tip_estimator(p);
  e->update({1, 2, 3}, 1000 * kMs);
  e->update({std::nan(""), 0, 0}, 1033 * kMs);  // ignored
  e->update({1, 2, 3}, 900 * kMs);              // backwards: ignored
  e->update({1, 2, 3}, 1000 * kMs);             // repeated: ignored
  ASSERT_TRUE(e->predict(1033 * kMs));
  EXPECT_NEAR(e->predict(1033 * kMs)->x, 1, 1e-9);
  // A jump after a gap (the hand reappears elsewhere, mid-motion): it starts
  // afresh there rather than gliding from the stale place.
  e->update({80, -40, 30}, 3000 * kMs);
  EXPECT_NEAR(e->predict(3000 * kMs)->x, 80, 1e-9);
  // A sudden stop: the prediction comes back to the resting finger.
  e->reset();
  for (int i = 0; i < 30; ++i) e->update({i * 10.0, 0, 20}, i * (33 * kMs));  // 300 mm/s
  for (int i = 30; i < 60; ++i) e->update({290, 0, 20}, i * (33 * kMs));      // stopped at 290
  const auto rest = e->predict(60 * (33 * kMs));
  ASSERT_TRUE(rest);
  EXPECT_NEAR(rest->x, 290, 1.5);
  // Extreme values stay finite.
  e->reset();
  e->update({1e12, -1e12, 1e12}, 0);
  e->update({-1e12, 1e12, -1e12}, 1);
  ASSERT_TRUE(e->predict(2));
  EXPECT_TRUE(finite(*e->predict(2)));
}

/// Tracks a pair whose views were rendered with the hand at two instants.
TEST(SkewCompensation, AMovingHandSeenAtTwoInstantsIsTriangulatedWhereItIsBetweenThem) {
  const Rig rig;
  synth::SynthEffects fx;
  // The hand moves along the rig's X (across the views: the disparity's direction) at 300 mm/s.
  auto pose_at = [](double t) {
    synth::HandPose p;
    p.tip_mm = {50 + 300 * t, 450, 40};
    return p;
  };
  auto view = [&](int c, double t) {
    synth::StereoFrame f = synth::render_stereo(rig, pose_at(t), fx);
    return std::move(f.image[std::size_t(c)]);
  };
  const double skew_s = 0.015;
  TrackerConfig cfg;
  cfg.background.enabled = false;  // the synthetic room is plain: colour alone finds the hand
  StereoTracker compensated(rig, cfg), plain(rig, cfg);
  double err_compensated = 0, err_plain = 0;
  int n = 0;
  for (int i = 0; i < 12; ++i) {
    const double tl = i / 30.0, tr = tl + skew_s;  // the right camera exposes 15 ms later
    const common::BgrImage l = view(0, tl), r = view(1, tr);
    const PairTimes times{std::int64_t(tl * 1e9), std::int64_t(tr * 1e9)};
    const StereoResult a = compensated.track(l.view(), r.view(), times);
    const std::int64_t mid_ns = times.left_ns + (times.right_ns - times.left_ns) / 2;
    const StereoResult b = plain.track(l.view(), r.view(), PairTimes{mid_ns, mid_ns});
    ASSERT_EQ(a.status, TrackStatus::ok) << i;
    ASSERT_EQ(b.status, TrackStatus::ok) << i;
    EXPECT_EQ(a.tip_time_ns, mid_ns);  // the left extrapolated half the skew forward, the right interpolated back
    EXPECT_EQ(a.skew_ns, times.left_ns - times.right_ns);
    if (i == 0) {
      EXPECT_FALSE(a.compensated[0] || a.compensated[1]) << "no history yet: the views are used as they are";
    }
    if (i < 3) continue;
    EXPECT_TRUE(a.compensated[0] && a.compensated[1]) << "both views brought to the middle instant";
    const Vec3 truth = pose_at(0.5 * (tl + tr)).tip_mm;
    err_compensated += norm(*a.tip_mm - truth);
    err_plain += norm(*b.tip_mm - truth);
    ++n;
  }
  EXPECT_LT(err_compensated / n, 0.5 * err_plain / n)
      << "compensated " << err_compensated / n << " mm, as if simultaneous " << err_plain / n << " mm";
}

}  // namespace
}  // namespace lippmann::vision
