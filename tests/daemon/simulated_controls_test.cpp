// The simulated webcams' controls (service/daemon/simulated_controls.h):
// what the policy sets takes the webcam model's effect away, and the policy
// runs over them as over a real camera's.
#include "service/daemon/simulated_controls.h"

#include <gtest/gtest.h>

#include "service/daemon/camera_control_policy.h"

namespace lippmann::daemon {
namespace {

using drivers::Control;
constexpr std::int64_t kS = 1'000'000'000;

synth::WebcamModel webcam() {
  synth::WebcamModel m = **synth::parse_camera_model("webcam");
  m.seed = 3;
  return m;
}

TEST(SimulatedControls, AutoUntilSetThenTheLocksTakeTheEffectsAway) {
  SimulatedControls c(webcam(), 0);
  EXPECT_TRUE(c.has(Control::auto_exposure) && c.has(Control::exposure) && c.has(Control::gain) &&
              c.has(Control::white_balance) && c.has(Control::power_line));
  synth::WebcamModel m = c.model_for(10);
  EXPECT_EQ(m.exposure, synth::WebcamExposure::smooth);
  EXPECT_FALSE(m.power_line_locked);
  // The gain get() reports in auto is the exposure loop's at the last frame.
  EXPECT_NEAR(*c.get(Control::gain).value, 100 * synth::webcam_frame(webcam(), 0, 10).gain, 1e-9);
  const double auto_us = *c.get(Control::exposure).value;
  // A power line that does not match the light's ripple (60 Hz mains against
  // a 100 Hz ripple) leaves the flicker; the right one ends it and the
  // exposure loop picks whole ripple periods.
  EXPECT_EQ(c.set(Control::power_line, 60), "");
  EXPECT_FALSE(c.model_for(11).power_line_locked);
  EXPECT_EQ(c.set(Control::power_line, 50), "");
  EXPECT_TRUE(c.model_for(12).power_line_locked);
  EXPECT_DOUBLE_EQ(*c.get(Control::exposure).value, 10'000);
  EXPECT_NE(auto_us, 10'000);
  // Locked at the same light: the gain stays where it was set, no wander.
  EXPECT_EQ(c.set(Control::auto_exposure, 0), "");
  EXPECT_EQ(c.set(Control::exposure, 10'000), "");
  EXPECT_EQ(c.set(Control::gain, 120), "");
  m = c.model_for(13);
  EXPECT_EQ(m.exposure, synth::WebcamExposure::locked);
  EXPECT_DOUBLE_EQ(m.locked_gain, 1.2);
  EXPECT_DOUBLE_EQ(synth::webcam_frame(m, 0, 13).gain, synth::webcam_frame(m, 0, 500).gain);
  EXPECT_FALSE(m.white_balance_locked);
  EXPECT_EQ(c.set(Control::auto_white_balance, 0), "");
  EXPECT_TRUE(c.model_for(14).white_balance_locked);
  // Out of range, or a control it lacks: refused, nothing changed.
  EXPECT_NE(c.set(Control::gain, 4000), "");
  EXPECT_DOUBLE_EQ(*c.get(Control::gain).value, 120);
  EXPECT_NE(c.set(Control::red_gain, 1.1), "");
  EXPECT_FALSE(c.get(Control::red_gain).value.has_value());
}

TEST(SimulatedControls, ThePolicyLocksThemMatchedOnceTheRoomsAreLearned) {
  SimulatedControls left(webcam(), 0), right(webcam(), 1);
  CameraControlPolicy policy({.lock = true, .power_line_hz = 50, .settle_s = 1});
  policy.open({&left, &right}, 0);
  EXPECT_TRUE(left.model_for(0).power_line_locked && right.model_for(0).power_line_locked);
  EXPECT_EQ(left.model_for(1).exposure, synth::WebcamExposure::smooth);
  static_cast<void>(policy.step({RoomState{true, 0}, RoomState{true, 0}}, 2 * kS));
  EXPECT_EQ(policy.phase(), CameraControlPolicy::Phase::locked);
  const synth::WebcamModel l = left.model_for(60), r = right.model_for(60);
  EXPECT_EQ(l.exposure, synth::WebcamExposure::locked);
  EXPECT_EQ(r.exposure, synth::WebcamExposure::locked);
  EXPECT_TRUE(l.white_balance_locked && r.white_balance_locked);
  // With the power line set both loops ran at whole ripple periods: matched.
  EXPECT_DOUBLE_EQ(*left.get(Control::exposure).value, *right.get(Control::exposure).value);
  // Locked where the loop was: the light stays within the gain's wander.
  EXPECT_NEAR(l.locked_gain, 1.0, 0.3);
}

}  // namespace
}  // namespace lippmann::daemon
