// The camera control policy (service/daemon/camera_control_policy.h) against
// fake control sets (fake_camera_controls.h): it settles in auto, locks once
// both rooms are learned, matches the cameras, relocks after a real change,
// copes with a camera that refuses, and sets the power-line frequency.

#include "service/daemon/camera_control_policy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/daemon/fake_camera_controls.h"

namespace lippmann::daemon {
namespace {

using drivers::Control;
using testing::FakeCameraControls;

constexpr std::int64_t kS = 1'000'000'000;
constexpr RoomState kLearning{false, 0};
constexpr RoomState kKnown{true, 0};

struct Rig {
  FakeCameraControls left = FakeCameraControls::webcam(), right = FakeCameraControls::webcam();
  CameraControlPolicy policy;
  explicit Rig(ControlPolicyConfig c = {}) : policy(c) {}
  void open() { policy.open({&left, &right}, 0); }
};

TEST(CameraControlPolicy, SettlesInAutoThenLocksOnceBothRoomsAreLearned) {
  Rig r;
  r.left.auto_exposure_us = 10'000;
  r.right.auto_exposure_us = 11'000;
  r.right.auto_gain = 50;
  r.right.auto_kelvin = 4700;
  r.open();
  // Open puts both back in auto (a device keeps what the last process set).
  EXPECT_EQ(r.left.value(Control::auto_exposure), 1);
  EXPECT_EQ(r.right.value(Control::auto_white_balance), 1);
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::settling);

  EXPECT_TRUE(r.policy.step({kKnown, kKnown}, kS).empty());         // not settle_s in auto yet
  EXPECT_TRUE(r.policy.step({kKnown, kLearning}, 3 * kS).empty());  // the right room is still learning
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::settling);
  const auto log = r.policy.step({kKnown, kKnown}, 3 * kS);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::locked);
  EXPECT_EQ(r.policy.locks(), 1);

  // Matched: both at the geometric mean of the auto exposures (rounded to the
  // fake's units: none), gain each its own, white balance at the mean.
  const double mean = std::sqrt(10'000.0 * 11'000.0);
  for (FakeCameraControls* cam : {&r.left, &r.right}) {
    EXPECT_EQ(cam->value(Control::auto_exposure), 0);
    EXPECT_NEAR(cam->value(Control::exposure), mean, 1e-6);
    EXPECT_EQ(cam->value(Control::auto_white_balance), 0);
    EXPECT_EQ(cam->value(Control::white_balance), 4600);
  }
  EXPECT_EQ(r.left.value(Control::gain), 40);
  EXPECT_EQ(r.right.value(Control::gain), 50);
  EXPECT_NE(r.policy.exposure_match().find("matched at 10.488"), std::string::npos) << r.policy.exposure_match();

  // status: which controls each camera has, which are locked and at what value.
  const nlohmann::json j = r.policy.report();
  EXPECT_EQ(j["phase"], "locked");
  EXPECT_EQ(j["left"]["controls"].size(), 6u);
  EXPECT_EQ(j["left"]["controls"][1]["native"], "exposure_time_absolute");
  EXPECT_EQ(j["left"]["exposure"]["state"], "locked");
  EXPECT_NEAR(j["right"]["exposure"]["values"]["exposure_us"].get<double>(), mean, 1e-6);
  EXPECT_EQ(j["right"]["exposure"]["values"]["gain"], 50);
  EXPECT_EQ(j["right"]["white_balance"]["values"]["white_balance_k"], 4600);
  // Nothing is set again while nothing changes.
  const std::size_t sets = r.left.sets.size();
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(r.policy.step({kKnown, kKnown}, 4 * kS + i * kS / 30).empty());
  EXPECT_EQ(r.left.sets.size(), sets);
}

TEST(CameraControlPolicy, RelocksAfterARealChangeAtTheNewAutoValues) {
  Rig r;
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  ASSERT_EQ(r.policy.phase(), CameraControlPolicy::Phase::locked);
  // The lights go down: the left room relearns.
  const auto log = r.policy.step({RoomState{false, 1}, kKnown}, 10 * kS);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("the left room changed"), std::string::npos) << log[0];
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::settling);
  EXPECT_EQ(r.policy.relocks(), 1);
  EXPECT_EQ(r.left.value(Control::auto_exposure), 1);
  EXPECT_EQ(r.right.value(Control::auto_exposure), 1);
  EXPECT_EQ(r.left.value(Control::auto_white_balance), 1);
  // The cameras' auto exposure follows the dimmer room.
  r.left.auto_exposure_us = r.right.auto_exposure_us = 30'000;
  EXPECT_TRUE(r.policy.step({RoomState{true, 1}, kKnown}, 11 * kS).empty());  // settle_s not over
  r.policy.step({RoomState{true, 1}, kKnown}, 12 * kS + 1);
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::locked);
  EXPECT_EQ(r.policy.locks(), 2);
  EXPECT_NEAR(r.left.value(Control::exposure), 30'000, 1e-6);
  EXPECT_NEAR(r.right.value(Control::exposure), 30'000, 1e-6);
  // The count the lock saw is the new baseline: no relock without a new change.
  EXPECT_TRUE(r.policy.step({RoomState{true, 1}, kKnown}, 20 * kS).empty());
}

TEST(CameraControlPolicy, ARelearnRightAfterTheLockIsTheLocksOwnStepAndKeepsIt) {
  Rig r;
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  const auto log = r.policy.step({RoomState{false, 1}, RoomState{false, 1}}, 3 * kS + kS / 2);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("the lock stays"), std::string::npos) << log[0];
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::locked);
  EXPECT_EQ(r.policy.relocks(), 0);
  // A later change is a real one.
  r.policy.step({RoomState{true, 2}, RoomState{true, 1}}, 30 * kS);
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::settling);
}

TEST(CameraControlPolicy, ACameraWhoseExposureCannotBeLockedStaysInAutoAndTheOtherLocksAtItsOwn) {
  Rig r;
  r.left.auto_exposure_us = 10'000;
  r.right.auto_exposure_us = 12'000;
  r.right.refuse_manual[Control::auto_exposure] = "fake: auto_exposure = 1 refused: Permission denied";
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  const CameraControlPolicy::CameraState& right = r.policy.camera(1);
  EXPECT_EQ(right.exposure.state, "auto (lock refused: fake: auto_exposure = 1 refused: Permission denied)");
  EXPECT_TRUE(right.exposure.values.empty());
  // The left camera is not matched to a camera that keeps moving.
  EXPECT_EQ(r.policy.camera(0).exposure.state, "locked");
  EXPECT_NEAR(r.left.value(Control::exposure), 10'000, 1e-6);
  EXPECT_NE(r.policy.exposure_match().find("unmatched"), std::string::npos);
  // White balance is another control: locked on both.
  EXPECT_EQ(right.white_balance.state, "locked");
  EXPECT_EQ(r.policy.report()["right"]["exposure"]["state"], right.exposure.state);
}

TEST(CameraControlPolicy, ACameraThatTakesManualModeButNotTheValueGoesBackToAuto) {
  Rig r;
  r.left.refuse[Control::exposure] = "fake: exposure_time_absolute = 100 refused: Input/output error";
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  EXPECT_EQ(r.policy.camera(0).exposure.state.rfind("auto (lock refused: ", 0), 0u);
  EXPECT_EQ(r.left.value(Control::auto_exposure), 1);  // not left in manual at a value it never took
  EXPECT_EQ(r.policy.camera(1).exposure.state, "locked");
  EXPECT_NE(r.policy.exposure_match().find("the left camera refused"), std::string::npos) << r.policy.exposure_match();
  // A relock after a real change tries the refused camera again.
  r.left.refuse.clear();
  r.policy.step({RoomState{false, 1}, kKnown}, 10 * kS);
  r.policy.step({RoomState{true, 1}, kKnown}, 13 * kS);
  EXPECT_EQ(r.policy.camera(0).exposure.state, "locked");
}

TEST(CameraControlPolicy, TwoCamerasAtVeryDifferentExposuresAreEachLockedAtTheirOwn) {
  Rig r;
  r.left.auto_exposure_us = 8'000;    // facing the window
  r.right.auto_exposure_us = 33'000;  // facing the dark corner
  r.open();
  const auto log = r.policy.step({kKnown, kKnown}, 3 * kS);
  EXPECT_NEAR(r.left.value(Control::exposure), 8'000, 1e-6);
  EXPECT_NEAR(r.right.value(Control::exposure), 33'000, 1e-6);
  EXPECT_EQ(r.policy.camera(0).exposure.state, "locked");
  EXPECT_EQ(r.policy.camera(1).exposure.state, "locked");
  EXPECT_NE(r.policy.exposure_match().find("unmatched: auto exposures 8 ms and 33 ms differ by x4.125"),
            std::string::npos)
      << r.policy.exposure_match();
  bool said = false;
  for (const std::string& l : log) said = said || l.find("unmatched") != std::string::npos;
  EXPECT_TRUE(said);
  // Just within the ratio they are matched, each clamped to its own range.
  Rig near;
  near.left.auto_exposure_us = 10'000;
  near.right.auto_exposure_us = 15'000;
  near.open();
  near.policy.step({kKnown, kKnown}, 3 * kS);
  EXPECT_NEAR(near.left.value(Control::exposure), std::sqrt(150e6), 1e-6);
}

TEST(CameraControlPolicy, WhiteBalancesFarApartAreEachLockedAtTheirOwn) {
  Rig r;
  r.left.auto_kelvin = 3000;
  r.right.auto_kelvin = 5500;
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  EXPECT_EQ(r.left.value(Control::white_balance), 3000);
  EXPECT_EQ(r.right.value(Control::white_balance), 5500);
  EXPECT_NE(r.policy.white_balance_match().find("unmatched"), std::string::npos);
}

TEST(CameraControlPolicy, LibcameraColourGainsAreMatchedAtTheirMeans) {
  Rig r;
  r.left = FakeCameraControls::libcamera();
  r.right = FakeCameraControls::libcamera();
  r.right.auto_red = 1.9;
  r.right.auto_blue = 1.5;
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  for (FakeCameraControls* cam : {&r.left, &r.right}) {
    EXPECT_EQ(cam->value(Control::auto_white_balance), 0);
    EXPECT_NEAR(cam->value(Control::red_gain), 1.85, 1e-9);
    EXPECT_NEAR(cam->value(Control::blue_gain), 1.45, 1e-9);
  }
  EXPECT_EQ(r.policy.camera(0).power_line, "none");  // libcamera 0.0.3 has no flicker control to set
}

TEST(CameraControlPolicy, SetsThePowerLineAtOpenOrLeavesTheCamerasOwn) {
  Rig r({.power_line_hz = 50});
  r.right = FakeCameraControls::gain_only();
  r.right.refuse[Control::power_line] = "fake: 50 Hz refused";
  r.open();
  EXPECT_EQ(r.left.value(Control::power_line), 50);
  EXPECT_EQ(r.policy.camera(0).power_line, "50 Hz");
  EXPECT_EQ(r.policy.camera(1).power_line, "refused: fake: 50 Hz refused");

  Rig own({.power_line_hz = 0});
  own.open();
  EXPECT_FALSE(own.left.was_set(Control::power_line));
  EXPECT_EQ(own.left.value(Control::power_line), 60);
  EXPECT_EQ(own.policy.camera(0).power_line, "left as the camera has it");

  Rig sixty({.lock = false, .power_line_hz = 60});
  sixty.open();  // set even when nothing is locked
  EXPECT_TRUE(sixty.left.was_set(Control::power_line));
}

TEST(CameraControlPolicy, ACameraWithNothingToLockIsReportedAsSuchAndTheOtherLocks) {
  Rig r;
  r.right = FakeCameraControls::gain_only();  // vivid-like: no exposure, no white balance
  FakeCameraControls none_at_all = FakeCameraControls::webcam();
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  EXPECT_EQ(r.policy.camera(1).exposure.state, "none");
  EXPECT_EQ(r.policy.camera(1).white_balance.state, "none");
  EXPECT_FALSE(r.right.was_set(Control::gain));  // gain alone is never touched
  EXPECT_EQ(r.policy.camera(0).exposure.state, "locked");

  CameraControlPolicy p;
  p.open({&none_at_all, nullptr}, 0);  // a source without controls (null)
  p.step({kKnown, kKnown}, 3 * kS);
  EXPECT_EQ(p.report()["right"]["controls"].size(), 0u);
  EXPECT_EQ(p.camera(0).exposure.state, "locked");
}

TEST(CameraControlPolicy, OffLeavesExposureAndWhiteBalanceToTheCameras) {
  Rig r({.lock = false});
  r.open();
  for (int i = 0; i < 10; ++i) r.policy.step({kKnown, kKnown}, i * kS);
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::off);
  EXPECT_TRUE(r.left.sets.empty());
  EXPECT_TRUE(r.right.sets.empty());
  EXPECT_EQ(r.policy.camera(0).exposure.state, "left alone (cameras.lock_controls = false)");
}

TEST(CameraControlPolicy, AConfiguredWhiteBalanceIsTheUsersAndLeftAlone) {
  Rig r({.white_balance_configured = true});
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  EXPECT_FALSE(r.left.was_set(Control::auto_white_balance));
  EXPECT_EQ(r.policy.camera(0).white_balance.state, "left alone (cameras.auto_white_balance is set)");
  EXPECT_EQ(r.policy.camera(0).exposure.state, "locked");
}

TEST(CameraControlPolicy, ANewRoomModelCountingFromZeroIsNoChange) {
  Rig r;
  r.open();
  r.policy.step({RoomState{true, 3}, RoomState{true, 2}}, 3 * kS);
  ASSERT_EQ(r.policy.phase(), CameraControlPolicy::Phase::locked);
  r.policy.step({kKnown, kKnown}, 10 * kS);  // a reload made the tracker anew
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::locked);
  r.policy.step({RoomState{true, 1}, kKnown}, 20 * kS);  // its first relearn is a change
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::settling);
}

TEST(CameraControlPolicy, ClosingPutsWhatWasLockedBackInAutoThenTouchesNothing) {
  Rig r;
  r.right.refuse_manual[Control::auto_white_balance] = "fake: no manual white balance";
  r.open();
  r.policy.step({kKnown, kKnown}, 3 * kS);
  ASSERT_EQ(r.left.value(Control::auto_exposure), 0);
  r.policy.close();
  EXPECT_EQ(r.left.value(Control::auto_exposure), 1);
  EXPECT_EQ(r.left.value(Control::auto_white_balance), 1);
  EXPECT_EQ(r.right.value(Control::auto_exposure), 1);
  EXPECT_EQ(r.right.value(Control::auto_white_balance), 1);
  const std::size_t sets = r.left.sets.size();
  r.policy.step({kKnown, kKnown}, 10 * kS);
  EXPECT_EQ(r.left.sets.size(), sets);
  EXPECT_EQ(r.policy.phase(), CameraControlPolicy::Phase::closed);
}

}  // namespace
}  // namespace lippmann::daemon

namespace lippmann::daemon {
namespace {

TEST(CameraControlPolicy, ACameraThatRefusesAutoAtOpenIsReportedAsItIs) {
  FakeCameraControls left = FakeCameraControls::webcam(), right = FakeCameraControls::webcam();
  left.refuse[Control::auto_exposure] = "fake: read-only";
  CameraControlPolicy p;
  p.open({&left, &right}, 0);  // left is in auto already (the fake's default)
  EXPECT_EQ(p.camera(0).exposure.state, "auto (set refused: fake: read-only)");
  p.step({kKnown, kKnown}, 3 * kS);
  EXPECT_EQ(p.camera(0).exposure.state, "auto (lock refused: fake: read-only)");
  EXPECT_EQ(p.camera(1).exposure.state, "locked");
}

}  // namespace
}  // namespace lippmann::daemon
