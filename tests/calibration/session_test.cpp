// The calibration session on its own, fed tracking results as the daemon
// would: markers shown in turn, the first hold's skin fit, the outcome.

#include "calibration/session.h"

#include <gtest/gtest.h>

#include <random>

namespace lippmann::calibration {
namespace {

using vision::Vec3;

constexpr std::int64_t kFrameNs = 33'000'000;

ProcedureConfig quick_config(bool renew_skin) {
  ProcedureConfig c;
  c.dwell_s = 0.2;
  c.settle_s = 0.1;
  c.timeout_s = 30;
  c.renew_skin = renew_skin;
  return c;
}

/// A consistent pair: the tip and its two views' tips, as the tracker reports them.
vision::StereoResult tip_at(Vec3 rig_mm) {
  vision::StereoResult r;
  r.status = vision::TrackStatus::ok;
  r.tip_mm = rig_mm;
  const vision::Rig rig;
  r.left_px = vision::project(rig, 0, rig_mm);
  r.right_px = vision::project(rig, 1, rig_mm);
  return r;
}

/// A user who holds the fingertip still on each marker (rig frame through
/// `mount`), 1 mm of jitter; returns the events seen, stops at the outcome.
std::vector<CalibrationSession::Event> run_user(CalibrationSession& s, const RigToDisplay& mount, std::int64_t& t,
                                                bool on_a_plane = false) {
  std::vector<CalibrationSession::Event> events;
  std::mt19937 rng(5);
  std::normal_distribution<double> jitter(0, 0.3);
  const common::ImageView none{};
  for (int frame = 0; frame < 3000; ++frame) {
    t += kFrameNs;
    Vec3 at = s.marker_mm();
    if (on_a_plane) at.z = 12;  // every touch at the same depth: a degenerate fit
    const Vec3 tip = mount.inverse(at) + Vec3{jitter(rng), jitter(rng), jitter(rng)};
    const CalibrationSession::Event e = s.feed(tip_at(tip), none, none, t);
    if (e == CalibrationSession::Event::none) continue;
    events.push_back(e);
    if (e == CalibrationSession::Event::finished || e == CalibrationSession::Event::refused) break;
  }
  return events;
}

TEST(CalibrationSession, ShowsEachMarkerInTurnAndFitsTheMountFromTheTouches) {
  const ProcedureConfig cfg = quick_config(false);
  render::DisplayParams display;
  RigToDisplay mount = default_rig_to_display();
  mount.rotation = rotation_from_degrees(1.5, -1, 0.5) * mount.rotation;
  mount.translation_mm = mount.translation_mm + Vec3{4, -3, 2};
  std::int64_t t = 0;
  CalibrationSession s(cfg, display, {}, vision::SkinParams{}, t);
  EXPECT_FALSE(s.sampling_skin());
  EXPECT_EQ(s.message(), "calibrating: marker 1 of 6");
  const render::ImageRGBA8 first = s.frame();
  EXPECT_EQ(first.width, display.panel_w_px);
  EXPECT_NE(std::count(first.pixels.begin(), first.pixels.end(), 255), 0) << "the marker is drawn";

  const auto events = run_user(s, mount, t);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back(), CalibrationSession::Event::finished) << s.message();
  EXPECT_EQ(std::count(events.begin(), events.end(), CalibrationSession::Event::marker_moved), 5);
  EXPECT_NE(s.frame().pixels, first.pixels) << "the marker moved";
  ASSERT_EQ(s.fit().status, FitStatus::ok);
  EXPECT_EQ(s.points(), 6);
  EXPECT_LT(rotation_angle_deg(s.fit().transform.rotation, mount.rotation), 0.3);
  EXPECT_LT(vision::norm(s.fit().transform.translation_mm - mount.translation_mm), 2.0);
  EXPECT_NE(s.message().find("fitted from 6 points"), std::string::npos) << s.message();
  EXPECT_EQ(s.skin_note(), "");
}

TEST(CalibrationSession, AFirstHoldWithoutHandPixelsKeepsTheSkinBoxAndSaysSo) {
  std::int64_t t = 0;
  CalibrationSession s(quick_config(true), render::DisplayParams{}, {}, vision::SkinParams{}, t);
  EXPECT_TRUE(s.sampling_skin());
  EXPECT_NE(s.message().find("learning the hand's colour"), std::string::npos);
  const auto events = run_user(s, default_rig_to_display(), t);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front(), CalibrationSession::Event::skin_fitted);
  ASSERT_TRUE(s.skin_fit());
  EXPECT_EQ(s.skin_fit()->status, vision::SkinFitStatus::too_few_samples);
  EXPECT_FALSE(s.renewed_skin());
  EXPECT_EQ(s.skin_note(), ", skin model kept (too_few_samples)");
  EXPECT_EQ(events.back(), CalibrationSession::Event::finished);
  EXPECT_NE(s.message().find("skin model kept"), std::string::npos) << s.message();
}

TEST(CalibrationSession, TouchesOnOnePlaneAreRefusedAndNoHandTimesOut) {
  std::int64_t t = 0;
  CalibrationSession flat(quick_config(false), render::DisplayParams{}, {}, vision::SkinParams{}, t);
  auto events = run_user(flat, default_rig_to_display(), t, /*on_a_plane=*/true);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back(), CalibrationSession::Event::refused);
  EXPECT_NE(flat.message().find("refused (degenerate)"), std::string::npos) << flat.message();

  ProcedureConfig cfg = quick_config(true);
  cfg.timeout_s = 1;
  CalibrationSession idle(cfg, render::DisplayParams{}, {}, vision::SkinParams{}, 0);
  const vision::StereoResult no_hand;
  CalibrationSession::Event e = CalibrationSession::Event::none;
  for (std::int64_t now = 0; now < 2'000'000'000 && e == CalibrationSession::Event::none; now += kFrameNs)
    e = idle.feed(no_hand, {}, {}, now);
  EXPECT_EQ(e, CalibrationSession::Event::refused);
  EXPECT_NE(idle.message().find("timed out while learning the hand's colour"), std::string::npos) << idle.message();
}

}  // namespace
}  // namespace lippmann::calibration
