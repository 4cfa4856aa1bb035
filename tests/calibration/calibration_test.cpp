// The calibration's pure parts: the rig-to-display fit and its refusals, the
// procedure's touch detection, the session that shows the markers and learns
// the hand's colour.

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <cmath>
#include <random>

#include "calibration/procedure.h"
#include "calibration/rig_to_display.h"
#include "calibration/session.h"

namespace lippmann::calibration {
namespace {

using vision::Vec3;

std::vector<Vec3> targets() {
  return ProcedureConfig{}.targets_mm;
}

/// What the tracker reports for a consistent pair at rig_mm (the seed rig).
Sighting seen_at(Vec3 rig_mm) {
  const vision::Rig rig;
  return {rig_mm, vision::project(rig, 0, rig_mm), vision::project(rig, 1, rig_mm)};
}

// ------------------------------------------------------------------ fit

TEST(RigToDisplayFit, RecoversRandomRigidTransforms) {
  rc::check([]() {
    const double rx = *rc::gen::inRange(-30, 30), ry = *rc::gen::inRange(-30, 30), rz = *rc::gen::inRange(-180, 180);
    const Vec3 t{double(*rc::gen::inRange(-500, 500)), double(*rc::gen::inRange(-500, 500)),
                 double(*rc::gen::inRange(-500, 500))};
    RigToDisplay truth{rotation_from_degrees(rx, ry, rz), t};
    std::vector<Vec3> rig, disp = targets();
    for (const Vec3& d : disp) rig.push_back(truth.inverse(d));
    const FitResult f = fit_rig_to_display(rig, disp, FitLimits{});
    RC_ASSERT(f.status == FitStatus::ok);
    RC_ASSERT(rotation_angle_deg(f.transform.rotation, truth.rotation) < 1e-6);
    RC_ASSERT(vision::norm(f.transform.translation_mm - truth.translation_mm) < 1e-6);
    RC_ASSERT(f.rms_mm < 1e-6);
  });
}

TEST(RigToDisplayFit, ToleratesTouchNoiseWithinTheResidualLimit) {
  const RigToDisplay truth = default_rig_to_display();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1.0);
  std::vector<Vec3> rig, disp = targets();
  for (const Vec3& d : disp) rig.push_back(truth.inverse(d) + Vec3{n(rng), n(rng), n(rng)});
  const FitResult f = fit_rig_to_display(rig, disp, FitLimits{});
  ASSERT_EQ(f.status, FitStatus::ok) << f.message;
  EXPECT_LT(rotation_angle_deg(f.transform.rotation, truth.rotation), 3.0);
  EXPECT_GT(f.rms_mm, 0.2);
  EXPECT_LT(f.rms_mm, 2.5);
}

TEST(RigToDisplayFit, RefusesTooFewCoplanarScaledAndPoorFits) {
  const RigToDisplay truth = default_rig_to_display();
  std::vector<Vec3> disp = targets(), rig;
  for (const Vec3& d : disp) rig.push_back(truth.inverse(d));

  EXPECT_EQ(fit_rig_to_display({rig.begin(), rig.begin() + 3}, {disp.begin(), disp.begin() + 3}, {}).status,
            FitStatus::too_few_points);

  std::vector<Vec3> flat_d, flat_r;  // all on z = 12: a plane
  for (const Vec3& d : disp) {
    flat_d.push_back({d.x, d.y, 12});
    flat_r.push_back(truth.inverse(flat_d.back()));
  }
  const FitResult planar = fit_rig_to_display(flat_r, flat_d, {});
  EXPECT_EQ(planar.status, FitStatus::degenerate) << planar.message;
  EXPECT_NE(planar.message.find("plane"), std::string::npos);

  std::vector<Vec3> scaled;  // the rig model is 20 % too large
  scaled.reserve(rig.size());
  for (const Vec3& r : rig) scaled.push_back(rig[0] + 1.2 * (r - rig[0]));
  const FitResult s = fit_rig_to_display(scaled, disp, {});
  EXPECT_EQ(s.status, FitStatus::scale_mismatch) << s.message;
  EXPECT_NEAR(s.scale, 1 / 1.2, 0.01);

  std::vector<Vec3> bad = rig;  // one touch 30 mm off
  bad[2] = bad[2] + Vec3{30, 0, 0};
  const FitResult p = fit_rig_to_display(bad, disp, {});
  EXPECT_EQ(p.status, FitStatus::poor_fit) << p.message;
  EXPECT_FALSE(p.message.empty());

  std::vector<Vec3> nan = rig;
  nan[1].y = std::nan("");
  EXPECT_EQ(fit_rig_to_display(nan, disp, {}).status, FitStatus::not_finite);
}

TEST(CalibrationProcedure, ATouchIsAStillDwellAfterTheSettleTimeTheSkinHoldComesFirst) {
  for (const bool renew_skin : {true, false}) {
    SCOPED_TRACE(renew_skin ? "with the skin hold" : "without the skin hold");
    ProcedureConfig cfg;
    cfg.targets_mm = {{-30, -20, 10}, {30, -20, 25}, {-30, 20, 30}, {30, 20, 15}, {0, 0, 8}};
    cfg.dwell_s = 0.3;
    cfg.settle_s = 0.2;
    cfg.renew_skin = renew_skin;
    const RigToDisplay truth = default_rig_to_display();
    CalibrationProcedure p(cfg, 0);
    EXPECT_EQ(p.sampling_skin(), renew_skin);
    std::int64_t t = 0;
    const std::int64_t step = 33'000'000;
    std::mt19937 rng(3);
    std::normal_distribution<double> jitter(0, 0.3);
    CalibrationProcedure::Step s = CalibrationProcedure::Step::running;
    int frames = 0, skin_holds = 0;
    while ((s == CalibrationProcedure::Step::running || s == CalibrationProcedure::Step::skin_sampled) &&
           frames < 1000) {
      t += step;
      ++frames;
      // A wobbly approach for the first 0.3 s of every marker, then still.
      const Vec3 target = truth.inverse(p.target_mm());
      const bool moving = (frames % 30) < 9;
      const Vec3 tip = target + Vec3{moving ? 20.0 * std::sin(frames) : jitter(rng), jitter(rng), jitter(rng)};
      s = p.feed(frames % 17 == 0 ? Sighting{} : seen_at(tip), t);
      if (s == CalibrationProcedure::Step::skin_sampled) {
        ++skin_holds;
        // The hold taught the colour only: no touch yet, marker 1 again.
        EXPECT_TRUE(p.touches_rig_mm().empty());
        EXPECT_EQ(p.target_index(), 0u);
        EXPECT_FALSE(p.sampling_skin());
      }
    }
    ASSERT_EQ(s, CalibrationProcedure::Step::finished);
    EXPECT_EQ(skin_holds, renew_skin ? 1 : 0);
    EXPECT_EQ(p.touches_rig_mm().size(), cfg.targets_mm.size());
    const FitResult f = p.fit();
    ASSERT_EQ(f.status, FitStatus::ok) << f.message;
    EXPECT_LT(vision::norm(f.transform.translation_mm - truth.translation_mm), 3.0);

    CalibrationProcedure never(cfg, 0);
    EXPECT_EQ(never.feed({}, std::int64_t(cfg.timeout_s * 1e9) + 1), CalibrationProcedure::Step::timed_out);
  }
}

TEST(CalibrationProcedure, TheSkinHoldIsStillInTheImagesEvenWhenThePairDoesNotTriangulate) {
  // Under a light the old colour box does not fit, each view sees its own
  // fragment of the hand: two still image tips, no 3D tip (epipolar
  // mismatch). That hold is what the skin phase is for; the CI run of
  // 61b59bc timed out on it for 60 s.
  ProcedureConfig cfg;
  cfg.dwell_s = 0.3;
  cfg.settle_s = 0.2;
  const std::int64_t step = 33'000'000;
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter_px(0, 0.7);
  const auto fragments = [&](double wander_px) {
    Sighting s;
    s.left_px = vision::Vec2{300 + wander_px + jitter_px(rng), 200 + jitter_px(rng)};
    s.right_px = vision::Vec2{350 + jitter_px(rng), 205 - wander_px + jitter_px(rng)};
    return s;
  };
  {
    CalibrationProcedure p(cfg, 0);
    CalibrationProcedure::Step s = CalibrationProcedure::Step::running;
    std::int64_t t = 0;
    while (s == CalibrationProcedure::Step::running && t < 5'000'000'000) s = p.feed(fragments(0), t += step);
    EXPECT_EQ(s, CalibrationProcedure::Step::skin_sampled);
    EXPECT_LT(double(t) * 1e-9, cfg.settle_s + cfg.dwell_s + 0.2) << "held from the first frame after the settle";
    // The touches need the 3D tip: the same sighting touches nothing.
    for (int i = 0; i < 60; ++i) EXPECT_EQ(p.feed(fragments(0), t += step), CalibrationProcedure::Step::running);
    EXPECT_TRUE(p.touches_rig_mm().empty());
  }
  {
    // A hand still moving in either view (a 10 px sweep each way) is no hold,
    // nor is one view alone.
    CalibrationProcedure p(cfg, 0);
    std::int64_t t = 0;
    for (int i = 0; i < 60; ++i) {
      EXPECT_EQ(p.feed(fragments(10 * std::sin(i * 0.7)), t += step), CalibrationProcedure::Step::running) << i;
      Sighting one = fragments(0);
      one.right_px.reset();
      EXPECT_EQ(p.feed(one, t += step), CalibrationProcedure::Step::running) << i;
    }
    EXPECT_TRUE(p.sampling_skin());
  }
  {
    // Non-finite image tips are no hold, and never a NaN mean.
    CalibrationProcedure p(cfg, 0);
    std::int64_t t = 0;
    Sighting nan = fragments(0);
    nan.left_px->x = std::nan("");
    for (int i = 0; i < 60; ++i) EXPECT_EQ(p.feed(nan, t += step), CalibrationProcedure::Step::running);
    EXPECT_TRUE(p.sampling_skin());
  }
}

}  // namespace
}  // namespace lippmann::calibration
