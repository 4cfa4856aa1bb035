// Issue 10's hard cases for the tracker with its background model: each
// answers a tip near the truth or a status, never NaN, never a crash. The
// frames come from synth/ (the seed's rig, the arm set's hand).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "synth/hand.h"
#include "synth/sets.h"
#include "tests/vision/learn_room.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

synth::HandPose arm_pose() {
  synth::HandPose p;
  p.arm = true;
  return p;
}

// The chosen pair's pixels and finger widths, for a failure message.
std::string describe(const StereoResult& r) {
  std::string out;
  for (const auto* cands : {&r.left_candidates, &r.right_candidates}) {
    const std::optional<Vec2>& px = cands == &r.left_candidates ? r.left_px : r.right_px;
    for (const TipCandidate& c : *cands)
      if (px && norm(c.px - *px) < 1e-9)
        out += " (" + std::to_string(c.px.x) + ", " + std::to_string(c.px.y) + ") width " + std::to_string(c.width_px) +
               " px, component " + std::to_string(c.component) + ";";
  }
  return out;
}

void expect_sane(const StereoResult& r, const char* what) {
  if (r.status == TrackStatus::ok) {
    ASSERT_TRUE(r.tip_mm.has_value()) << what;
    EXPECT_TRUE(std::isfinite(r.tip_mm->x) && std::isfinite(r.tip_mm->y) && std::isfinite(r.tip_mm->z)) << what;
  } else {
    EXPECT_FALSE(r.tip_mm.has_value()) << what << ": " << to_string(r.status);
  }
}

}  // namespace

// A tracked hand held still for a minute (1800 frames at 30 fps) is never
// learned as room: the tip stays on every frame.
TEST(RoomHardCases, AHandHeldStillForAMinuteIsNotAbsorbed) {
  const Rig rig;
  StereoTracker tracker(rig, {});
  lippmann::test::learn_room(tracker);
  const synth::StereoFrame f = synth::render_stereo(rig, arm_pose(), {});
  int ok = 0;
  double worst = 0;
  for (int i = 0; i < 1800; ++i) {
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    if (r.status != TrackStatus::ok) continue;
    ++ok;
    worst = std::max(worst, norm(*r.tip_mm - f.tip_mm));
  }
  EXPECT_EQ(ok, 1800);
  EXPECT_LT(worst, 6.0);
}

// The model is established only on a still room: a hand waved in from the
// first frame keeps it learning (no tip), it does not learn the hand.
TEST(RoomHardCases, ARoomSeenOnlyWithAMovingHandIsStillLearning) {
  const Rig rig;
  TrackerConfig cfg;
  cfg.background.max_learning_frames = 0;  // wait for quiet as long as it takes
  StereoTracker tracker(rig, cfg);
  for (int i = 0; i < 12; ++i) {
    synth::HandPose p = arm_pose();
    p.tip_mm = p.tip_mm + Vec3{-40.0 + 8 * i, 0, 0};
    const synth::StereoFrame f = synth::render_stereo(rig, p, {});
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    EXPECT_EQ(r.status, TrackStatus::learning) << i;
    expect_sane(r, "moving hand from the start");
  }
}

// The lights change at once: the model starts again (a few frames of
// `learning`), then the hand is found again.
TEST(RoomHardCases, ASuddenLightChangeRelearnsThenTracksAgain) {
  const Rig rig;
  StereoTracker tracker(rig, {});
  lippmann::test::learn_room(tracker);
  synth::SynthEffects dim;
  dim.light_level = 0.55;
  synth::HandPose none;
  none.present = false;
  const synth::StereoFrame room_dim = synth::render_stereo(rig, none, dim);
  const synth::StereoFrame hand_dim = synth::render_stereo(rig, arm_pose(), dim);
  StereoResult r = tracker.track(room_dim.image[0].view(), room_dim.image[1].view());
  expect_sane(r, "first dim frame");
  EXPECT_NE(r.status, TrackStatus::ok);
  EXPECT_GE(tracker.background(0).relearned() + tracker.background(1).relearned(), 1);
  for (int i = 0; i < 8; ++i) {
    r = tracker.track(room_dim.image[0].view(), room_dim.image[1].view());
    expect_sane(r, "dim room");
    EXPECT_NE(r.status, TrackStatus::ok) << i;
  }
  r = tracker.track(hand_dim.image[0].view(), hand_dim.image[1].view());
  ASSERT_EQ(r.status, TrackStatus::ok) << to_string(r.status);
  EXPECT_LT(norm(*r.tip_mm - hand_dim.tip_mm), 6.0);
}

// One camera covered (a black frame): one view, or learning after the
// global change, never a tip.
TEST(RoomHardCases, OneCameraCoveredGivesAStatus) {
  const Rig rig;
  StereoTracker tracker(rig, {});
  lippmann::test::learn_room(tracker);
  const synth::StereoFrame f = synth::render_stereo(rig, arm_pose(), {});
  BgrImage black(rig.width_px, rig.height_px);
  for (int i = 0; i < 10; ++i) {
    const StereoResult r = tracker.track(f.image[0].view(), black.view());
    expect_sane(r, "covered camera");
    EXPECT_NE(r.status, TrackStatus::ok) << i;
  }
}

// A hand the same colour as the wall behind it, wall and hand skin-coloured:
// the background model cannot see it where they match; a status or the tip.
// Until the finger-width check (and a width for the fragments too short for
// the axis fit) the shaded parts that differ from the wall formed fragments
// whose extremities met 48-132 mm from the tip.
TEST(RoomHardCases, AHandTheColourOfTheWallGivesATipOrAStatus) {
  const Rig rig;
  synth::SynthEffects fx;
  fx.background_rgb = fx.skin_rgb;
  StereoTracker tracker(rig, {});
  lippmann::test::learn_room(tracker, fx);
  const synth::StereoFrame f = synth::render_stereo(rig, arm_pose(), fx);
  std::string answers;
  for (int i = 0; i < 5; ++i) {
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    answers.append(" ").append(to_string(r.status));
    expect_sane(r, "skin-coloured wall");
    if (r.status == TrackStatus::ok) {
      EXPECT_LT(norm(*r.tip_mm - f.tip_mm), 10.0) << describe(r);
    }
  }
  std::cout << "[ measured ] a hand the colour of the wall:" << answers << "\n";
}

// Fingertips 1 to 6 px inside the image border: the true tip or a status,
// never a tip tens of mm away. Until extremities nearer than a cut were
// refused, 3 of 8 such pairs gave a tip 88 mm away (the cut finger is no
// candidate; the next extremity of both views met inside the volume).
TEST(RoomHardCases, ATipNearTheImageBorderIsTheTipOrAStatus) {
  const Rig rig;
  int ok = 0, cases = 0;
  for (int half_mm = 280; half_mm < 340; ++half_mm) {
    synth::HandPose p = arm_pose();
    p.tip_mm.z += 0.5 * half_mm;  // raise the hand until its tip nears the top border
    const synth::StereoFrame f = synth::render_stereo(rig, p, {});
    if (!f.tip_px[0] || !f.tip_px[1]) continue;
    const double margin = std::min(f.tip_px[0]->y, f.tip_px[1]->y);
    if (margin < 1 || margin > 6) continue;
    ++cases;
    StereoTracker tracker(rig, {});
    lippmann::test::learn_room(tracker);
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    expect_sane(r, "near the border");
    if (r.status == TrackStatus::ok) {
      ++ok;
      EXPECT_LT(norm(*r.tip_mm - f.tip_mm), 10.0) << "tip " << margin << " px from the border:" << describe(r);
    }
  }
  EXPECT_GE(cases, 1) << "no pose put the tip 1-6 px from the border";
  std::cout << "[ measured ] " << ok << " of " << cases << " tips 1-6 px from the border reported\n";
}

// The room is never seen without the hand: four poses in turn from the first
// frame, as the VM's recorded cameras showed them (YUYV). After
// max_learning_frames the model is taken as learned anyway; the cells the
// hand kept changing were never seen still, so they are judged on colour
// alone (at 533d23d the VM's daemon reported a tip 157 mm off, the reference
// there a blend of hand and wall; this test, then strictly cycling, 146 mm).
// What the hand covers in every pose is learned as room, which costs up to
// 9 mm on a few frames: the bound is 10 mm, the hard cases' "never tens of mm".
TEST(RoomHardCases, AHandPresentFromTheFirstFrameIsTrackedOnceTheRoomIsTakenAsLearned) {
  const Rig rig;
  std::vector<std::array<YuyvImage, 2>> frames;
  std::vector<Vec3> truth;
  for (int k = 0; k < 4; ++k) {
    synth::HandPose p = arm_pose();
    p.tip_mm = {20.0 + 8.0 * k, 450.0 - 5.0 * k, 40.0 + 3.0 * k};
    const synth::StereoFrame f = synth::render_stereo(rig, p, {});
    frames.push_back({bgr_to_yuyv(f.image[0].view()), bgr_to_yuyv(f.image[1].view())});
    truth.push_back(f.tip_mm);
  }
  int ok = 0, total = 0;
  double worst = 0;
  std::map<std::string, int> statuses;
  // Twelve runs of 100 frames as the VM's reader sees them: it misses a
  // written frame now and then (the index advances by 2 about one frame in
  // six), and the writer stamps the index in the top 8 rows.
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    StereoTracker tracker(rig, {});
    std::uint32_t lcg = seed * 2654435761u, index = seed;
    for (int i = 0; i < 100; ++i, ++total) {
      lcg = lcg * 1664525u + 1013904223u;
      index += (lcg >> 29) == 0 ? 2 : 1;
      const std::size_t k = index % 4;
      std::array<YuyvImage, 2> f = frames[k];
      for (YuyvImage& img : f)
        for (int y = 0; y < 8; ++y)
          for (int x = 0; x < img.width; ++x) {
            std::uint8_t* p = img.pixels.data() + (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 2;
            p[0] = x / 16 < 32 && ((index >> (x / 16)) & 1u) ? 235 : 16;
            p[1] = 128;
          }
      const StereoResult r = tracker.track(f[0].view(), f[1].view());
      expect_sane(r, "hand from the first frame");
      ++statuses[to_string(r.status)];
      if (r.status != TrackStatus::ok) continue;
      ++ok;
      const double e = norm(*r.tip_mm - truth[k]);
      EXPECT_LT(e, 10.0) << "run " << seed << " frame " << i;
      worst = std::max(worst, e);
    }
  }
  EXPECT_GE(ok, total / 4) << "tracked frames of " << total;
  std::cout << "[ measured ] " << ok << " of " << total << " frames tracked, worst tip " << worst << " mm;";
  for (const auto& [status, n] : statuses) std::cout << " " << status << " " << n;
  std::cout << "\n";
}

// A person walking behind the hand across both views, from the first frame
// (the rooms set's person runs, 80 frames long here): the room is never
// still, so it is taken as learned after max_learning_frames; the person is
// foreground and skin, and where it overlaps the hand the two are one
// component. Every answer is the tip (within 10 mm) or a status.
TEST(RoomHardCases, APersonWalkingBehindTheHandGivesTheTipOrAStatus) {
  const Rig rig;
  synth::RoomOptions room;
  room.person = true;
  room.hand_free_frames = 8;
  const std::vector<synth::SynthSample> run =
      synth::synth_sequence(rig, synth::SynthSet::arm, synth::SynthPath::sweep, 80, 21, room);
  StereoTracker tracker(rig, {});
  std::map<std::string, int> statuses;
  int ok = 0;
  double worst = 0;
  for (std::size_t i = 0; i < run.size(); ++i) {
    const synth::StereoFrame f = synth::render_stereo(rig, run[i].pose, run[i].effects);
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    expect_sane(r, "person behind the hand");
    ++statuses[to_string(r.status)];
    if (r.status != TrackStatus::ok) continue;
    ASSERT_TRUE(run[i].pose.present) << "a tip with no hand, frame " << i << ":" << describe(r);
    ++ok;
    const double e = norm(*r.tip_mm - f.tip_mm);
    EXPECT_LT(e, 10.0) << "frame " << i << ":" << describe(r);
    worst = std::max(worst, e);
  }
  std::cout << "[ measured ] a person walking behind: " << ok << " of " << run.size() << " frames tracked, worst tip "
            << worst << " mm;";
  for (const auto& [status, n] : statuses) std::cout << " " << status << " " << n;
  std::cout << "\n";
}
