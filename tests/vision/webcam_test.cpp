// Issue 22: the webcam camera model (synth/webcam.h) and the room model that
// expects a camera's photometry to move (vision/background.h, photometry).
// The model's facts first (reproducible, per camera, the locks take their
// effect away), then the hard cases: a gain that jumps every frame, flicker
// beating against the frame rate, two cameras at very different exposures,
// a white balance that swings with the hand, the lights switched off and on.
// Each gives the right tip or a status; with the photometry off the same
// sequences fail (the feature, not the data, makes them pass).

#include "synth/webcam.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "synth/hand.h"
#include "tests/vision/learn_room.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

synth::HandPose arm_pose(double dx = 0) {
  synth::HandPose p;
  p.arm = true;
  p.tip_mm = p.tip_mm + Vec3{dx, 0, 0};
  return p;
}

/// The light effects alone (no blur, BGR on the wire): what the room model answers.
synth::WebcamModel light_only(synth::WebcamExposure exposure) {
  synth::WebcamModel m = **synth::parse_camera_model("webcam-light");
  m.exposure = exposure;
  return m;
}

synth::SynthEffects with(const synth::WebcamModel& m, std::int64_t frame) {
  synth::SynthEffects fx;
  fx.noise_sigma = 2;
  fx.noise_seed = std::uint32_t(frame + 1);
  fx.webcam = std::make_shared<const synth::WebcamModel>(m);
  fx.frame_index = frame;
  return fx;
}

double mean_of(const BgrImage& img) {
  return std::accumulate(img.pixels.begin(), img.pixels.end(), 0.0) / double(img.pixels.size());
}

struct Outcome {
  int frames = 0, ok = 0, relearned = 0;
  double worst_mm = 0;
};

/// Room frames 0..learn-1 (no hand), then a hand moving slowly for `frames`.
Outcome track(const synth::WebcamModel& m, bool photometry, int learn = 10, int frames = 30) {
  const Rig rig;
  TrackerConfig cfg;
  cfg.background.photometry = photometry;
  StereoTracker tracker(rig, cfg);
  Outcome out;
  for (int f = 0; f < learn + frames; ++f) {
    synth::HandPose pose = arm_pose(f - learn);
    pose.present = f >= learn;
    const synth::StereoFrame s = synth::render_stereo(rig, pose, with(m, f));
    const StereoResult r = tracker.track(s.view(0), s.view(1));
    if (r.status == TrackStatus::ok) {
      EXPECT_TRUE(r.tip_mm && std::isfinite(r.tip_mm->x) && std::isfinite(r.tip_mm->y) && std::isfinite(r.tip_mm->z));
    } else {
      EXPECT_FALSE(r.tip_mm.has_value()) << to_string(r.status);
    }
    if (f < learn) {
      EXPECT_NE(r.status, TrackStatus::ok) << "a tip with no hand, frame " << f;
      continue;
    }
    ++out.frames;
    if (r.status != TrackStatus::ok) continue;
    ++out.ok;
    out.worst_mm = std::max(out.worst_mm, norm(*r.tip_mm - s.tip_mm));
  }
  out.relearned = int(tracker.background(0).relearned() + tracker.background(1).relearned());
  return out;
}

}  // namespace

TEST(WebcamModel, ItsFramesAreReproducibleAndEachCameraIsItsOwn) {
  const Rig rig;
  synth::WebcamModel m;
  m.seed = 7;
  const synth::StereoFrame a = synth::render_stereo(rig, arm_pose(), with(m, 12));
  const synth::StereoFrame b = synth::render_stereo(rig, arm_pose(), with(m, 12));
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(a.image[std::size_t(c)].pixels, b.image[std::size_t(c)].pixels) << c;
    EXPECT_EQ(a.yuyv[std::size_t(c)].pixels, b.yuyv[std::size_t(c)].pixels) << c;
  }
  // The two cameras draw their own exposure loop; frames apart differ.
  const synth::WebcamFrame l = synth::webcam_frame(m, 0, 12), r = synth::webcam_frame(m, 1, 12);
  EXPECT_NE(l.gain, r.gain);
  EXPECT_NE(l.exposure_ms, r.exposure_ms);
  EXPECT_NE(synth::webcam_frame(m, 0, 12).gain, synth::webcam_frame(m, 0, 40).gain);
  // Smooth: a few % a frame, about +-6 % over time.
  double worst_step = 0, sum2 = 0;
  for (int f = 1; f < 900; ++f) {
    const double g0 = std::log(synth::webcam_frame(m, 0, f - 1).gain), g1 = std::log(synth::webcam_frame(m, 0, f).gain);
    worst_step = std::max(worst_step, std::abs(g1 - g0));
    sum2 += g1 * g1;
  }
  EXPECT_LT(worst_step, 0.05);
  EXPECT_GT(std::sqrt(sum2 / 899), 0.03);
  EXPECT_LT(std::sqrt(sum2 / 899), 0.12);
  // Locked: no gain, no white balance drift.
  m.exposure = synth::WebcamExposure::locked;
  m.white_balance_locked = true;
  const synth::WebcamFrame k = synth::webcam_frame(m, 0, 12);
  EXPECT_EQ(k.gain, 1.0);
  EXPECT_EQ(k.wb, (std::array<double, 3>{1, 1, 1}));
}

TEST(WebcamModel, TheWireIsYuyvOrADecodedJpegAndThePowerLineLockEndsTheBands) {
  const Rig rig;
  synth::HandPose none;
  none.present = false;
  synth::WebcamModel m = **synth::parse_camera_model("webcam-yuyv");
  synth::StereoFrame f = synth::render_stereo(rig, none, with(m, 0));
  EXPECT_EQ(f.view(0).format, PixelFormat::yuyv);
  EXPECT_EQ(f.view(0).chroma, lippmann::common::ChromaFidelity::half_width);
  EXPECT_EQ(f.yuyv[1].pixels.size(), std::size_t(rig.width_px) * std::size_t(rig.height_px) * 2);
  m = **synth::parse_camera_model("webcam-mjpeg");
  const synth::StereoFrame jpeg = synth::render_stereo(rig, none, with(m, 0));
  m.wire = synth::WebcamWire::bgr;
  const synth::StereoFrame raw = synth::render_stereo(rig, none, with(m, 0));
  EXPECT_EQ(jpeg.view(0).format, PixelFormat::bgr8);
  // Decoded, the layout is a clean camera's; the view says what the wire did.
  EXPECT_EQ(jpeg.view(0).chroma, lippmann::common::ChromaFidelity::lossy);
  EXPECT_EQ(jpeg.view(1).chroma, lippmann::common::ChromaFidelity::lossy);
  EXPECT_EQ(raw.view(0).chroma, lippmann::common::ChromaFidelity::full);
  EXPECT_NE(jpeg.image[0].pixels, raw.image[0].pixels);  // the compression's loss
  EXPECT_LT(std::abs(mean_of(jpeg.image[0]) - mean_of(raw.image[0])), 2.0);
  // Flicker: rows read at different instants of the light's ripple; an
  // exposure of whole ripple periods (the power-line control) integrates it away.
  synth::WebcamModel fl = **synth::parse_camera_model("webcam-yuyv");
  fl.wire = synth::WebcamWire::bgr;
  fl.flicker_hz = 100;
  fl.flicker_amplitude = 0.3;
  fl.exposure_ms = {5, 5};
  auto band_spread = [&](const synth::WebcamModel& model) {
    const BgrImage img = synth::render_stereo(rig, none, with(model, 3)).image[0];
    double lo = 1e9, hi = 0;
    for (int y = 0; y < img.height; y += 8) {
      double s = 0;
      for (int x = 0; x < img.width; ++x) s += img.at(x, y)[1];
      lo = std::min(lo, s / img.width);
      hi = std::max(hi, s / img.width);
    }
    return hi - lo;
  };
  const double free_running = band_spread(fl);
  fl.power_line_locked = true;
  const double locked = band_spread(fl);
  EXPECT_GT(free_running, 10.0);
  EXPECT_LT(locked, 4.0);
}

// The gain drawn anew every frame (+-25 %): without the photometric estimate
// every frame looks like a changed room; with it the hand is found.
TEST(WebcamRoom, AGainThatJumpsEveryFrameIsTheCamerasNotTheRooms) {
  const synth::WebcamModel m = light_only(synth::WebcamExposure::jumping);
  const Outcome with_photometry = track(m, true);
  EXPECT_GE(with_photometry.ok, with_photometry.frames - 1);
  EXPECT_LT(with_photometry.worst_mm, 6.0);
  EXPECT_EQ(with_photometry.relearned, 0);
  const Outcome without = track(m, false);
  EXPECT_LT(without.ok, with_photometry.ok - 5) << "the photometry is what makes this pass";
}

// Mains flicker at 100 Hz against 30 fps: bands that drift from frame to frame.
TEST(WebcamRoom, FlickerBeatingAgainstTheFrameRateKeepsTheTip) {
  synth::WebcamModel m = light_only(synth::WebcamExposure::locked);
  m.white_balance_locked = true;
  m.flicker_amplitude = 0.3;
  m.exposure_ms = {4, 6};
  const Outcome r = track(m, true);
  EXPECT_GE(r.ok, r.frames - 1);
  EXPECT_LT(r.worst_mm, 6.0);
}

// One camera at twice the other's exposure, both wandering: each view has
// its own photometry.
TEST(WebcamRoom, TwoCamerasAtVeryDifferentExposuresEachHaveTheirOwnGain) {
  const Rig rig;
  StereoTracker tracker(rig, {});
  synth::WebcamModel m = light_only(synth::WebcamExposure::smooth);
  int ok = 0;
  for (int f = 0; f < 30; ++f) {
    synth::HandPose pose = arm_pose(f);
    pose.present = f >= 10;
    synth::StereoFrame s = synth::render_stereo(rig, pose, with(m, f));
    // The right camera 1.3 times the levels (about 1.8 times the light; clipping where bright).
    for (std::uint8_t& v : s.image[1].pixels) v = std::uint8_t(std::min(255.0, std::round(v * 1.3)));
    const StereoResult r = tracker.track(s.view(0), s.view(1));
    if (f < 10) {
      EXPECT_NE(r.status, TrackStatus::ok);
      continue;
    }
    if (r.status == TrackStatus::ok && norm(*r.tip_mm - s.tip_mm) < 6.0) ++ok;
  }
  EXPECT_GE(ok, 19);
}

// A white balance that answers the scene strongly (grey world): the hand
// close to the cameras fills much of the view and shifts the wall's colour.
TEST(WebcamRoom, AWhiteBalanceThatSwingsWithTheHandKeepsTheTip) {
  synth::WebcamModel m = light_only(synth::WebcamExposure::smooth);
  m.white_balance_response = 1.0;
  m.exposure_response = 1.0;
  const Rig rig;
  StereoTracker tracker(rig, {});
  int ok = 0;
  double worst = 0;
  for (int f = 0; f < 30; ++f) {
    synth::HandPose pose = arm_pose(0.5 * f);
    pose.tip_mm.y = 260;  // close: the hand and arm fill a large part of both views
    pose.present = f >= 10;
    const synth::StereoFrame s = synth::render_stereo(rig, pose, with(m, f));
    const StereoResult r = tracker.track(s.view(0), s.view(1));
    if (f < 10) continue;
    if (r.status != TrackStatus::ok) continue;
    ++ok;
    worst = std::max(worst, norm(*r.tip_mm - s.tip_mm));
  }
  EXPECT_GE(ok, 18);
  EXPECT_LT(worst, 8.0);
}

// The lights switched off (a tenth of the light) and on again: real changes,
// beyond any exposure loop; the room is learned again each time, no tip
// meanwhile, the hand found afterwards.
TEST(WebcamRoom, TheLightsOffAndOnAreARealChange) {
  const Rig rig;
  StereoTracker tracker(rig, {});
  synth::SynthEffects on, off;
  off.light_level = 0.1;
  synth::HandPose none;
  none.present = false;
  lippmann::test::learn_room(tracker, on);
  const synth::StereoFrame dark = synth::render_stereo(rig, none, off);
  const synth::StereoFrame lit = synth::render_stereo(rig, none, on);
  StereoResult r = tracker.track(dark.view(0), dark.view(1));
  EXPECT_NE(r.status, TrackStatus::ok);
  const long after_off = tracker.background(0).relearned();
  EXPECT_GE(after_off, 1);
  for (int i = 0; i < 10; ++i) EXPECT_NE(tracker.track(dark.view(0), dark.view(1)).status, TrackStatus::ok);
  r = tracker.track(lit.view(0), lit.view(1));
  EXPECT_NE(r.status, TrackStatus::ok);
  EXPECT_GT(tracker.background(0).relearned(), after_off);
  for (int i = 0; i < 10; ++i) EXPECT_NE(tracker.track(lit.view(0), lit.view(1)).status, TrackStatus::ok);
  const synth::StereoFrame hand = synth::render_stereo(rig, arm_pose(), on);
  r = tracker.track(hand.view(0), hand.view(1));
  ASSERT_EQ(r.status, TrackStatus::ok) << to_string(r.status);
  EXPECT_LT(norm(*r.tip_mm - hand.tip_mm), 6.0);
}
