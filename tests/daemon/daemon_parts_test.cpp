// The daemon's pure parts on their own: the retry backoff, the state derived
// from facts, the follower (tip in, layer target out), what a reload must
// redo, the frame statistics, the cameras' timing as status shows it.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "formats/image_io.h"
#include "service/daemon/backoff.h"
#include "service/daemon/cameras.h"
#include "service/daemon/config.h"
#include "service/daemon/daemon_state.h"
#include "service/daemon/follower.h"
#include "service/daemon/frame_stats.h"
#include "service/daemon/photon_clock.h"
#include "service/daemon/screenshot_cache.h"

namespace lippmann::daemon {
namespace {

using vision::Vec3;

TEST(Backoff, DoublesFromTheInitialDelayUpToTheMaximumAndResets) {
  Backoff b(0.5, 3);
  EXPECT_EQ(b.current_s(), 0);
  EXPECT_EQ(b.next_s(), 0.5);
  EXPECT_EQ(b.next_s(), 1.0);
  EXPECT_EQ(b.next_s(), 2.0);
  EXPECT_EQ(b.next_s(), 3.0);
  EXPECT_EQ(b.next_s(), 3.0);
  b.reset();
  EXPECT_EQ(b.next_s(), 0.5);
  b.next_s();
  b.set_limits(2, 4);  // a reload: the current delay is brought inside the new limits
  EXPECT_EQ(b.current_s(), 2.0);
  EXPECT_EQ(b.next_s(), 4.0);
}

TEST(DaemonState, IsDerivedFromTheFactsDegradedFirst) {
  StateFacts f;
  EXPECT_EQ(derive_state(f), DaemonState::degraded);  // no cameras
  f.cameras = true;
  EXPECT_EQ(derive_state(f), DaemonState::starting);
  f.presented = true;
  EXPECT_EQ(derive_state(f), DaemonState::idle);
  f.hand = true;
  EXPECT_EQ(derive_state(f), DaemonState::tracking);
  f.calibrating = true;
  EXPECT_EQ(derive_state(f), DaemonState::calibrating);
  f.output_failed = true;
  EXPECT_EQ(derive_state(f), DaemonState::degraded);
  for (DaemonState s : {DaemonState::starting, DaemonState::tracking, DaemonState::idle, DaemonState::calibrating,
                        DaemonState::degraded})
    EXPECT_NE(to_string(s), "unknown");
}

constexpr std::int64_t kMs = 1'000'000;

TEST(PhotonClock, HeadlessTheMedianCostIgnoresThePeriodicSlowFrameAPanelAddsVblankAndHalfARefresh) {
  PhotonClock c;
  EXPECT_EQ(c.expected_photon_ns(100 * kMs), 100 * kMs) << "nothing known yet: now";
  // Headless: 1 ms presents, every tenth a 12 ms one (a PNG written).
  for (int i = 0; i < 30; ++i) c.presented(i * (33 * kMs), i * (33 * kMs) + (i % 10 == 9 ? 12 : 1) * kMs);
  c.moved(kMs / 2);
  EXPECT_EQ(c.present_cost_ns(), kMs) << "the median, not a mean pulled up by the slow frames";
  EXPECT_EQ(c.expected_photon_ns(1000 * kMs), 1000 * kMs + kMs + kMs / 2);
  EXPECT_EQ(c.period_ns(), 0) << "no flips: headless";
  // A panel at 60 Hz (one vblank missed: the period is still the smallest interval).
  const std::int64_t period = 16'666'667;
  for (std::int64_t k : {0, 1, 2, 4, 5}) c.flipped(2000 * kMs + k * period);
  EXPECT_EQ(c.period_ns(), period);
  const std::int64_t last = 2000 * kMs + 5 * period;
  // Ready 2 ms after the last flip: shown at the next vblank, half a refresh later the middle row.
  EXPECT_EQ(c.photon_of_ready(last + 2 * kMs), last + period + period / 2);
  EXPECT_EQ(c.photon_of_ready(last + period + kMs), last + 2 * period + period / 2);
  EXPECT_EQ(c.photon_of_flip(last), last + period / 2);
  // A clock that went back starts the flips afresh; restart forgets them too.
  c.flipped(last - 100 * kMs);
  EXPECT_EQ(c.period_ns(), 0);
  c.flipped(last);
  c.restart();
  EXPECT_EQ(c.period_ns(), 0);
}

TEST(Follower, ATipMovesTheLayerClampedOverTheArrayAndIntoTheDepthRange) {
  FollowConfig cfg;
  cfg.enter_frames = 1;
  cfg.volume_mm = std::pair{Vec3{-1000, -1000, -1000}, Vec3{1000, 1000, 1000}};
  Follower f(cfg);
  f.set_scene({0, 0, 18}, 30, 20);
  const calibration::RigToDisplay identity{};
  // Inside: the target is the (filtered) tip itself; the first sample passes the filter as it is.
  Follower::Step s = f.feed(Vec3{5, -4, 20}, identity, 0, 0, 0);
  ASSERT_TRUE(s.target_mm && s.tip_display_mm);
  EXPECT_NEAR(s.target_mm->x, 5, 1e-9);
  EXPECT_NEAR(s.target_mm->z, 20, 1e-9);
  EXPECT_TRUE(f.hand());
  // Far out: the layer stays over the array and within [depth_min, depth_max].
  f.restart(0);
  s = f.feed(Vec3{500, -500, 900}, identity, 1000 * kMs, 1000 * kMs, 1000 * kMs);
  ASSERT_TRUE(s.target_mm);
  EXPECT_EQ(s.target_mm->x, 30);
  EXPECT_EQ(s.target_mm->y, -20);
  EXPECT_EQ(s.target_mm->z, cfg.depth_max_mm);
  EXPECT_EQ(s.tip_display_mm->x, 500) << "the tip itself is reported unclamped";
  // Depth not followed: the layer keeps its home depth.
  cfg.follow_depth = false;
  f.set_config(cfg);
  s = f.feed(Vec3{1, 1, 35}, identity, 2000 * kMs, 2000 * kMs, 2000 * kMs);
  EXPECT_EQ(s.target_mm->z, 18);
  // The calibration maps rig to display.
  calibration::RigToDisplay shift{};
  shift.translation_mm = {10, 0, 0};
  f.restart(0);
  s = f.feed(Vec3{1, 1, 20}, shift, 3000 * kMs, 3000 * kMs, 3000 * kMs);
  EXPECT_NEAR(s.tip_display_mm->x, 11, 1e-9);
}

TEST(Follower, WithoutAHandTheLayerHoldsThenGoesHome) {
  FollowConfig cfg;
  cfg.idle_hold_s = 2;
  cfg.enter_frames = 1;
  Follower f(cfg);
  f.set_scene({1, 2, 18}, 30, 20);
  f.feed(Vec3{5, 5, 20}, {}, 0, 0, 0);
  Follower::Step s = f.feed(std::nullopt, {}, 1000 * kMs, 1000 * kMs, 1000 * kMs);
  EXPECT_FALSE(f.hand());
  EXPECT_FALSE(s.tip_display_mm);
  EXPECT_FALSE(s.target_mm) << "held for idle_hold_s";
  EXPECT_FALSE(f.idle(1999 * kMs));
  s = f.feed(std::nullopt, {}, 2000 * kMs, 2000 * kMs, 2000 * kMs);
  ASSERT_TRUE(s.target_mm);
  EXPECT_EQ(s.target_mm->x, 1);
  EXPECT_EQ(s.target_mm->z, 18);
  ASSERT_TRUE(f.idle(5000 * kMs));
  // After a calibration (restart) the hold starts again.
  f.restart(5000 * kMs);
  EXPECT_FALSE(f.idle(6000 * kMs));
}

TEST(Follower, ATipMovesNothingUntilItHasBeenInsideTheVolumeForEnterFrames) {
  FollowConfig cfg;
  cfg.enter_frames = 3;
  cfg.idle_hold_s = 0.5;
  Follower f(cfg);
  f.set_scene({0, 0, 18}, 30, 20);
  const auto [lo, hi] = f.volume_mm();
  EXPECT_EQ(lo.x, -60);  // the array +- the 30 mm margin
  EXPECT_EQ(hi.y, 50);
  EXPECT_EQ(lo.z, -30);
  EXPECT_EQ(hi.z, cfg.reach_mm);
  std::int64_t t = 0;
  auto at = [&](std::optional<Vec3> tip) {
    t += 33 * kMs;
    return f.feed(tip, {}, t, t, t);
  };
  // Two pairs inside, then one outside (a wall 1 m away): the run starts again.
  EXPECT_EQ(at(Vec3{5, 5, 20}).verdict, Follower::Verdict::entering);
  EXPECT_EQ(at(Vec3{5, 5, 20}).verdict, Follower::Verdict::entering);
  const Follower::Step wall = at(Vec3{5, 5, 1000});
  EXPECT_EQ(wall.verdict, Follower::Verdict::outside_volume);
  EXPECT_FALSE(wall.target_mm);
  EXPECT_FALSE(f.hand());
  for (int k = 0; k < 2; ++k) {
    const Follower::Step s = at(Vec3{5, 5, 20});
    EXPECT_EQ(s.verdict, Follower::Verdict::entering);
    EXPECT_FALSE(s.target_mm) << "entering moves nothing";
  }
  const Follower::Step in = at(Vec3{5, 5, 20});
  EXPECT_EQ(in.verdict, Follower::Verdict::followed);
  ASSERT_TRUE(in.target_mm);
  EXPECT_TRUE(f.hand());
  // A tip only ever outside: the layer holds, then goes home, never follows it.
  for (int k = 0; k < 30; ++k) {
    const Follower::Step s = at(Vec3{300, 0, 20});
    EXPECT_EQ(s.verdict, Follower::Verdict::outside_volume);
    if (s.target_mm) {
      EXPECT_EQ(*s.target_mm, (Vec3{0, 0, 18}));
    }
  }
}

TEST(ReloadPlan, EveryCameraKeyReopensTheCamerasOnlyTheirSectionsCount) {
  const DaemonConfig base = default_config();
  EXPECT_TRUE(plan_reload(base, base, true).reopen_cameras);
  const ReloadPlan same = plan_reload(base, base, false);
  EXPECT_FALSE(same.reopen_cameras || same.reopen_output || same.new_thread_pool);

  // Keys the hand-written comparison used to miss: height_px, max_skew_ms, auto_white_balance.
  for (int k = 0; k < 6; ++k) {
    DaemonConfig next = base;
    next.cameras.kind = CameraConfig::Kind::v4l2;
    DaemonConfig old = next;
    switch (k) {
      case 0:
        next.cameras.height_px = 720;
        break;
      case 1:
        next.cameras.max_skew_ms = 5;
        break;
      case 2:
        next.cameras.auto_white_balance = false;
        break;
      case 3:
        next.cameras.left = "/dev/video9";
        break;
      case 4:
        next.rig_file = "/etc/lippmann/rig.toml";
        break;
      case 5:
        next.cameras.fps = 60;
        break;
    }
    EXPECT_TRUE(plan_reload(old, next, false).reopen_cameras) << "change " << k;
    EXPECT_FALSE(plan_reload(old, next, false).reopen_output) << "change " << k;
  }
  // [simulation] matters only to simulated cameras.
  DaemonConfig sim = base, sim2 = base;
  sim.cameras.kind = sim2.cameras.kind = CameraConfig::Kind::simulated;
  sim2.simulation.radius_mm = 10;
  EXPECT_TRUE(plan_reload(sim, sim2, false).reopen_cameras);
  sim.cameras.kind = sim2.cameras.kind = CameraConfig::Kind::v4l2;
  EXPECT_FALSE(plan_reload(sim, sim2, false).reopen_cameras);

  DaemonConfig out = base;
  out.output.connector = "HDMI-A-2";
  EXPECT_TRUE(plan_reload(base, out, false).reopen_output);
  out = base;
  out.output.threads = base.output.threads + 1;
  EXPECT_TRUE(plan_reload(base, out, false).new_thread_pool);
  DaemonConfig follow = base;
  follow.follow.idle_hold_s = 9;
  const ReloadPlan p = plan_reload(base, follow, false);
  EXPECT_FALSE(p.reopen_cameras || p.reopen_output || p.new_thread_pool);
}

TEST(FrameStats, RateOverTheLastTwoSecondsAndStagePercentiles) {
  FrameStats s;
  EXPECT_EQ(s.fps(), 0);
  StageTimes t;
  for (int i = 0; i <= 100; ++i) {
    t.capture_ns = std::int64_t(i) * 50 * kMs;
    t.track_us = 500;
    t.follow_us = 100;
    // 20 frames/s, 3 ms capture to present; the first 60 on the GPU, 5 ms.
    const bool gpu = i < 60;
    s.presented(t, t.capture_ns + 2 * kMs, t.capture_ns + (gpu ? 5 : 3) * kMs, gpu ? "gpu" : "cpu");
  }
  EXPECT_NEAR(s.fps(), 20, 0.01);
  s.pair_taken(40, std::nullopt);
  const auto r = s.latency_report();
  EXPECT_NEAR(r["capture_to_present"]["p50"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(r["by_backend"]["gpu"]["capture_to_present"]["p50"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(r["by_backend"]["cpu"]["capture_to_present"]["p99"].get<double>(), 3.0, 1e-9);
  EXPECT_EQ(r["by_backend"]["cpu"]["present"]["samples"], 41);
  EXPECT_NEAR(r["by_backend"]["gpu"]["present"]["p99"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(r["track"]["p50"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(r["simulated_capture"]["samples"], 0);
  EXPECT_EQ(r["source"]["samples"], 1);
}

// What each camera's last frame said: a UVC webcam's stamp with its
// exposure, a camera that says neither; one that has sent nothing yet.
TEST(CameraTiming, StatusShowsEachCamerasSourceExposureAndPeriod) {
  drivers::Frame uvc;
  uvc.timestamp_source = drivers::TimestampSource::start_of_exposure;
  uvc.exposure_ns = 15'600'000;  // exposure_time_absolute = 156
  uvc.frame_period_ns = 33'333'333;
  TimingReport t{.left = CameraTiming::of(uvc), .right = CameraTiming{}};
  nlohmann::json j = timing_json(t);
  EXPECT_EQ(j["left"]["timestamp_source"], "start_of_exposure");
  EXPECT_NEAR(j["left"]["exposure_ms"].get<double>(), 15.6, 1e-9);
  EXPECT_NEAR(j["left"]["period_ms"].get<double>(), 33.333333, 1e-6);
  EXPECT_EQ(j["right"]["timestamp_source"], "unknown");
  EXPECT_TRUE(j["right"]["exposure_ms"].is_null());
  EXPECT_TRUE(j["right"]["period_ms"].is_null());
  t.right.reset();
  EXPECT_TRUE(timing_json(t)["right"].is_null());
}

// Issue 26, defect 6: an 8192 x 5120 panel's PNG took the loop 1.26 s a
// screenshot. A frame over kInlinePixels is copied, encoded off the loop and
// answered with a retry; the retry gets the PNG of the frame as it was at
// the first request. A small frame is encoded at once.
TEST(ScreenshotCache, ALargeFrameIsEncodedOffTheLoopAndTheRetryGetsThatFrame) {
  render::ImageRGBA8 big(1500, 1000);  // 1.5 Mpx > kInlinePixels
  for (std::size_t i = 0; i < big.pixels.size(); ++i) big.pixels[i] = std::uint8_t(i * 7);
  const render::ImageRGBA8 shown = big;
  ScreenshotCache cache;
  const std::int64_t t0 = 5'000'000'000;
  auto ask = [&](std::int64_t t) {
    return cache.reply(t, 42, [&]() -> const render::ImageRGBA8& { return big; }, {{"extra", 1}});
  };
  const ControlReply first = ask(t0);
  const auto j = nlohmann::json::parse(first.json);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["busy"], true);
  EXPECT_EQ(j["retry"], "screenshot");
  EXPECT_GE(j["retry_after_ms"].get<int>(), 20);
  EXPECT_TRUE(first.payload.empty());
  EXPECT_EQ(cache.encoded_off_loop(), 1U);
  // The panel changes after the request: the PNG is of what it showed then.
  std::fill(big.pixels.begin(), big.pixels.end(), std::uint8_t(0));
  ControlReply r;
  for (int k = 0; k < 500; ++k) {  // the encode takes some tens of ms
    r = ask(t0 + 1'000'000);
    if (nlohmann::json::parse(r.json)["ok"] == true) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto done = nlohmann::json::parse(r.json);
  ASSERT_EQ(done["ok"], true) << r.json;
  EXPECT_EQ(done["frame"], 42);
  EXPECT_EQ(done["extra"], 1);
  EXPECT_EQ(done["png_bytes"], r.payload.size());
  const std::vector<std::uint8_t> png(r.payload.begin(), r.payload.end());
  EXPECT_EQ(formats::decode_image("screenshot", png).pixels, shown.pixels);
  EXPECT_EQ(cache.encoded_off_loop(), 1U) << "one encode for the request and its retries";
  // At most four PNG replies a second, all clients together.
  const auto again = nlohmann::json::parse(ask(t0 + 2'000'000).json);
  EXPECT_EQ(again["busy"], true) << again;
  EXPECT_EQ(nlohmann::json::parse(ask(t0 + 260'000'000).json)["ok"], true);
  // A small frame: at once, on the loop.
  ScreenshotCache small_cache;
  const render::ImageRGBA8 small(64, 48);
  const ControlReply at_once = small_cache.reply(
      t0, 1, [&]() -> const render::ImageRGBA8& { return small; }, nlohmann::json::object());
  EXPECT_EQ(nlohmann::json::parse(at_once.json)["ok"], true);
  EXPECT_EQ(small_cache.encoded_off_loop(), 0U);
}

}  // namespace
}  // namespace lippmann::daemon
