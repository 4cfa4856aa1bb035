// The daemon's controllers in-process, each on its own: the event loop's
// handlers, the reload coalescer, the command router, the tracking pipeline,
// the calibration controller and the presenter (headless, on the CPU).

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "calibration/rig_to_display.h"
#include "common/clock.h"
#include "formats/calibration_file.h"
#include "render/cpu_renderer.h"
#include "service/daemon/calibration_controller.h"
#include "service/daemon/command_router.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/presenter.h"
#include "service/daemon/reload_coalescer.h"
#include "service/daemon/tracking_pipeline.h"
#include "synth/hand.h"
#include "tests/common/test_files.h"
#include "tests/daemon/headless_presenter.h"

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;
using vision::Vec3;

/// A pipe whose read end the loop watches; write() makes it readable.
struct Pipe {
  int fds[2] = {-1, -1};
  Pipe() { EXPECT_EQ(::pipe(fds), 0); }
  ~Pipe() {
    ::close(fds[0]);
    ::close(fds[1]);
  }
  void write() const { EXPECT_EQ(::write(fds[1], "x", 1), 1); }
  void drain() const {
    char b[16];
    EXPECT_GT(::read(fds[0], b, sizeof b), 0);
  }
};

TEST(EventLoop, EachDescriptorRunsItsOwnHandlerThenTheAfterBatchHooksInOrder) {
  EventLoop loop;
  Pipe a, b;
  std::vector<std::string> calls;
  EventLoop::Watch wa = loop.add_fd(a.fds[0], [&] {
    a.drain();
    calls.emplace_back("a");
  });
  EventLoop::Watch wb = loop.add_fd(b.fds[0], [&] {
    b.drain();
    calls.emplace_back("b");
  });
  loop.add_after_batch([&] { calls.emplace_back("after1"); });
  loop.add_after_batch([&] { calls.emplace_back("after2"); });
  b.write();
  EXPECT_EQ(loop.run_once(1000), 1);
  EXPECT_EQ(calls, (std::vector<std::string>{"b", "after1", "after2"}));
  calls.clear();
  a.write();
  b.write();
  EXPECT_EQ(loop.run_once(1000), 2);
  ASSERT_EQ(calls.size(), 4u);
  EXPECT_EQ(calls[2], "after1");
  EXPECT_EQ(calls[3], "after2");

  // A Watch reset stops the handler: the descriptor is no longer watched.
  wa.reset();
  calls.clear();
  a.write();
  EXPECT_EQ(loop.run_once(50), 0);
  EXPECT_EQ(calls, (std::vector<std::string>{"after1", "after2"}));
}

TEST(EventLoop, AHandlerMayRemoveAnotherOfTheSameBatchOrItselfAndStopTheLoop) {
  EventLoop loop;
  Pipe a, b;
  int a_calls = 0, b_calls = 0;
  EventLoop::Watch wa, wb;
  // Whichever runs first removes both: the other, though ready in the same
  // batch, is never called.
  wa = loop.add_fd(a.fds[0], [&] {
    ++a_calls;
    wb.reset();
    wa.reset();  // its own: the handler object lives until it returns
  });
  wb = loop.add_fd(b.fds[0], [&] {
    ++b_calls;
    wa.reset();
    wb.reset();
  });
  a.write();
  b.write();
  loop.run_once(1000);
  EXPECT_EQ(a_calls + b_calls, 1);
  EXPECT_FALSE(wa.active());
  EXPECT_FALSE(wb.active());

  Timer t;
  int fired = 0;
  EventLoop::Watch wt = loop.add_timer(t, [&] {
    ++fired;
    loop.stop();
  });
  t.arm(0.01);
  loop.run();  // returns because the timer's handler stops it
  EXPECT_EQ(fired, 1);
  EXPECT_TRUE(loop.stopping());
}

TEST(ReloadCoalescer, TheDelayKeepsReloadsAnIntervalApartAndNeverBelowTenMilliseconds) {
  constexpr std::int64_t s = 1'000'000'000;
  EXPECT_DOUBLE_EQ(ReloadCoalescer::delay_s(100 * s, 0, 1.0), 0.01);  // never reloaded
  EXPECT_DOUBLE_EQ(ReloadCoalescer::delay_s(100 * s, 99 * s, 1.0), 0.01);
  EXPECT_NEAR(ReloadCoalescer::delay_s(100 * s, 100 * s - s / 4, 1.0), 0.75, 1e-9);
  EXPECT_NEAR(ReloadCoalescer::delay_s(100 * s, 100 * s, 1.0), 1.0, 1e-9);
}

TEST(ReloadCoalescer, AStormOfRequestsIsOneReloadNowAndOneAtTheIntervalsEnd) {
  EventLoop loop;
  std::vector<std::pair<std::string, std::int64_t>> reloads;
  ReloadCoalescer c(
      loop, [&](const std::string& why) { reloads.emplace_back(why, common::monotonic_now_ns()); }, 0.3);
  for (int i = 0; i < 5; ++i) c.request();
  for (int k = 0; k < 100 && reloads.empty(); ++k) loop.run_once(20);
  ASSERT_EQ(reloads.size(), 1u);
  EXPECT_EQ(reloads[0].first, "SIGHUP (5 coalesced)");
  for (int i = 0; i < 7; ++i) c.request();  // during the interval: one more, at its end
  for (int k = 0; k < 200 && reloads.size() < 2; ++k) loop.run_once(20);
  ASSERT_EQ(reloads.size(), 2u);
  EXPECT_EQ(reloads[1].first, "SIGHUP (7 coalesced)");
  EXPECT_GE(double(reloads[1].second - reloads[0].second) * 1e-9, 0.29);
  EXPECT_EQ(c.reloads(), 2u);
  EXPECT_EQ(c.report()["requests"], 12);

  // A reload asked for directly is at once and restarts the interval.
  c.reload_now("verb");
  ASSERT_EQ(reloads.size(), 3u);
  EXPECT_EQ(reloads[2].first, "verb");
  EXPECT_FALSE(c.report()["pending"].get<bool>());
}

TEST(CommandRouter, AnswersByTheTableTestVerbsOnlyWhenEnabledUnknownVerbsListTheTable) {
  CommandRouter r;
  EXPECT_THROW(r.bind("no-such-verb", [](const std::string&) { return ControlReply{}; }), std::logic_error);
  EXPECT_EQ(r.unbound().size(), control_verbs().size());
  std::string got;
  for (const VerbInfo& v : control_verbs())
    r.bind(v.name, [&got, name = std::string(v.name)](const std::string& arg) {
      got = name;
      got.append("(").append(arg).append(")");
      return ok_reply(true, name);
    });
  EXPECT_TRUE(r.unbound().empty());

  const ControlReply a = r.route({"align", "rotation +0.5"});
  EXPECT_EQ(got, "align(rotation +0.5)");
  EXPECT_NE(a.json.find("\"ok\":true"), std::string::npos);

  got.clear();
  const ControlReply t = r.route({"test-stall", "100"});
  EXPECT_TRUE(got.empty()) << "a test verb ran with the hooks off";
  EXPECT_NE(t.json.find("unknown request"), std::string::npos);
  EXPECT_EQ(t.json.find("test-stall,"), std::string::npos) << "the hidden verbs are listed: " << t.json;
  r.enable_test_verbs(true);
  r.route({"test-stall", "100"});
  EXPECT_EQ(got, "test-stall(100)");

  const ControlReply u = r.route({"bogus", ""});
  for (const VerbInfo& v : control_verbs()) EXPECT_NE(u.json.find(v.name), std::string::npos) << v.name;

  const std::string md = control_verbs_markdown();
  for (const VerbInfo& v : control_verbs())
    EXPECT_NE(md.find("| `" + std::string(v.name) + "` |"), std::string::npos) << v.name;
}

drivers::StereoPair synthetic_pair(const vision::Rig& rig, std::optional<Vec3> tip_rig_mm) {
  synth::HandPose pose;
  if (tip_rig_mm)
    pose.tip_mm = *tip_rig_mm;
  else
    pose.present = false;
  synth::StereoFrame f = synth::render_stereo(rig, pose, synth::SynthEffects{});
  drivers::StereoPair p;
  p.left = drivers::Frame::from_bgr(std::move(f.image[0]), 1, 0);
  p.right = drivers::Frame::from_bgr(std::move(f.image[1]), 1, 0);
  return p;
}

TEST(TrackingPipeline, TracksAPairCountsWhatMovedNothingAndReportsTheTip) {
  TrackingPipeline t;
  t.configure(vision::Rig{}, vision::TrackerConfig{}, false);
  const drivers::StereoPair room = synthetic_pair(t.rig(), std::nullopt);
  vision::StereoResult r;
  for (int i = 0; i < 40; ++i) r = t.track(room, i == 0 ? 3 : 0);  // the room is learned
  EXPECT_NE(r.status, vision::TrackStatus::ok);
  EXPECT_FALSE(t.tip_rig_mm());
  const Vec3 truth{50, 450, 40};
  r = t.track(synthetic_pair(t.rig(), truth), 0);
  ASSERT_EQ(r.status, vision::TrackStatus::ok) << vision::to_string(r.status);
  ASSERT_TRUE(t.tip_rig_mm());
  EXPECT_LT(vision::norm(*t.tip_rig_mm() - truth), 6.0);
  t.set_tip_display_mm(Vec3{1, 2, 3});
  t.reject("entering");
  const nlohmann::json j = t.report();
  EXPECT_EQ(j["pairs"], 41);
  EXPECT_EQ(j["superseded_pairs"], 3);
  EXPECT_EQ(j["fingertip"]["track"], "ok");
  EXPECT_EQ(j["fingertip"]["rejected"]["entering"], 1);
  std::uint64_t not_ok = 0;
  for (const auto& [reason, n] : j["fingertip"]["rejected"].items())
    if (reason != "entering") not_ok += n.get<std::uint64_t>();
  EXPECT_EQ(not_ok, 40u);  // every room pair, by the tracker's status
  EXPECT_EQ(j["fingertip"]["display_mm"][2], 3.0);
}

/// Feeds `controller` the tip a still finger at each marker gives, through
/// the rig mounted at `truth` (display from rig), from t = now on.
struct TouchDriver {
  CalibrationController& controller;
  calibration::RigToDisplay truth;
  std::int64_t now_ns = 1'000'000'000;

  void feed_for(double seconds, std::optional<Vec3> tip_display) {
    const int frames = int(seconds * 30);
    for (int i = 0; i < frames && controller.active(); ++i) {
      vision::StereoResult r;
      if (tip_display) {
        r.status = vision::TrackStatus::ok;
        r.tip_mm = truth.inverse(*tip_display);
        r.left_px = vision::Vec2{100, 100};
        r.right_px = vision::Vec2{100, 100};
      }
      controller.feed(r, {}, {}, now_ns);
      now_ns += 33'333'333;
    }
  }
};

TEST(CalibrationController, TouchesAtTheMarkersFitTheMountSaveItAndEndTheSession) {
  const fs::path state = lippmann::test::temp_dir("calibration_controller");
  TrackingPipeline tracking;
  int ended = 0, markers = 0;
  std::optional<Vec3> shown;
  CalibrationController c(tracking, {.marker_shown =
                                         [&](std::optional<Vec3> m) {
                                           ++markers;
                                           shown = m;
                                         },
                                     .skin_renewed = {},
                                     .ended = [&] { ++ended; }});
  c.load(state);
  calibration::ProcedureConfig cfg;
  cfg.renew_skin = false;
  calibration::RigToDisplay truth = calibration::default_rig_to_display();
  truth.rotation = calibration::rotation_from_degrees(2, -1, 1.5) * truth.rotation;
  truth.translation_mm = truth.translation_mm + Vec3{3, -2, 1};

  c.start(cfg, render::DisplayParams{}, {}, 1'000'000'000);
  ASSERT_TRUE(c.active());
  EXPECT_EQ(markers, 1);
  EXPECT_FALSE(c.frame().empty());
  TouchDriver d{c, truth};
  for (int k = 0; k < 20 && c.active(); ++k) d.feed_for(1.2, shown);
  EXPECT_FALSE(c.active());
  EXPECT_EQ(ended, 1);
  EXPECT_FALSE(shown.has_value()) << "the marker is still shown after the end";
  EXPECT_EQ(markers, int(cfg.targets_mm.size()) + 1);
  EXPECT_LT(calibration::rotation_angle_deg(c.calibration().transform.rotation, truth.rotation), 0.1);
  EXPECT_LT(vision::norm(c.calibration().transform.translation_mm - truth.translation_mm), 0.5);
  ASSERT_TRUE(fs::exists(formats::calibration_path(state)));
  const formats::Calibration saved = formats::read_calibration(formats::calibration_path(state));
  EXPECT_LT(vision::norm(saved.transform.translation_mm - truth.translation_mm), 0.5);
  EXPECT_EQ(c.report()["calibration"]["points"], int(cfg.targets_mm.size()));
}

TEST(CalibrationController, AFitFromOnePointIsRefusedAndAnAbortKeepsTheOldCalibration) {
  const fs::path state = lippmann::test::temp_dir("calibration_refused");
  TrackingPipeline tracking;
  int ended = 0;
  CalibrationController c(tracking, {.marker_shown = {}, .skin_renewed = {}, .ended = [&] { ++ended; }});
  c.load(state);
  const calibration::RigToDisplay before = c.calibration().transform;
  calibration::ProcedureConfig cfg;
  cfg.renew_skin = false;
  c.start(cfg, render::DisplayParams{}, {}, 1'000'000'000);
  // Every touch lands at the same point whatever the marker: degenerate.
  TouchDriver d{c, calibration::default_rig_to_display()};
  for (int k = 0; k < 20 && c.active(); ++k) d.feed_for(1.2, Vec3{0, 0, 20});
  EXPECT_FALSE(c.active());
  EXPECT_EQ(ended, 1);
  EXPECT_NE(c.report()["calibration"]["message"].get<std::string>().find("refused"), std::string::npos)
      << c.report()["calibration"]["message"];
  EXPECT_FALSE(fs::exists(formats::calibration_path(state)));
  EXPECT_EQ(c.calibration().transform.translation_mm.x, before.translation_mm.x);

  c.start(cfg, render::DisplayParams{}, {}, 1'000'000'000);
  EXPECT_TRUE(tracking.tracker().background_held());
  c.abort("calibration aborted: a camera went away");
  EXPECT_FALSE(c.active());
  EXPECT_FALSE(tracking.tracker().background_held());
  EXPECT_EQ(ended, 2);
  EXPECT_EQ(c.report()["calibration"]["message"], "calibration aborted: a camera went away");
}

TEST(Presenter, DrawsTheSceneAndImagesIntoTheSinkAndCountsThem) {
  EventLoop loop;
  const TestHooks hooks;
  Presenter p(loop, nullptr, hooks, {});
  test::configure_headless(p, RenderConfig::Backend::cpu);
  EXPECT_EQ(p.present_scene(0), Presenter::Result::failed) << "no scene yet";

  const render::Scene s = test::one_layer_scene();
  auto r = std::make_unique<render::CpuRenderer>(s, render::Effects{});
  r->render();
  p.show(std::move(r), s, render::Effects{});
  ASSERT_TRUE(p.has_scene());
  EXPECT_STREQ(p.scene_backend(), "cpu");
  EXPECT_EQ(p.present_scene(5), Presenter::Result::presented);
  const render::ImageRGBA8 at_home = p.output().sink().shown();
  EXPECT_TRUE(p.move_layer(0, 12, 0, 10).ok);
  EXPECT_FALSE(p.move_layer(0, std::nan(""), 0, 10).ok);
  EXPECT_FALSE(p.move_layer(3, 0, 0, 10).ok);
  EXPECT_EQ(p.present_scene(6), Presenter::Result::presented);
  EXPECT_NE(p.output().sink().shown().pixels, at_home.pixels) << "the move did not reach the sink";

  render::ImageRGBA8 marker(at_home.width, at_home.height);
  EXPECT_EQ(p.present_image(marker, 0), Presenter::Result::presented);
  EXPECT_EQ(p.output().sink().shown().pixels, marker.pixels);
  EXPECT_EQ(p.frames(), 3u);
  EXPECT_EQ(p.last_backend(), "cpu");
  EXPECT_EQ(p.report()["backend"], "cpu");
  EXPECT_EQ(p.screenshot(true).pixels, marker.pixels);  // what the panel shows
}

}  // namespace
}  // namespace lippmann::daemon
