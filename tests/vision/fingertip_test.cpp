// Fingertip detection in one view and in the stereo tracker: the hard
// cases (empty frame, all skin, tiny blobs, a blob touching every border, one
// camera without a hand, identical images, odd sizes) and synthetic hands.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "synth/hand.h"
#include "tests/vision/learn_room.h"
#include "vision/skin.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

constexpr std::uint8_t kSkin[3] = {140, 172, 224};  // BGR

BgrImage plain(int w, int h) {
  BgrImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = 110;
      p[1] = 90;
      p[2] = 70;
    }
  return img;
}

void paint_disc(BgrImage& img, double cx, double cy, double r) {
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) std::copy(kSkin, kSkin + 3, img.at(x, y));
}

void paint_rect(BgrImage& img, int x0, int y0, int x1, int y1) {
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) std::copy(kSkin, kSkin + 3, img.at(x, y));
}

// A 2D "hand": a palm disc, a pointing finger (a rectangle with a round end)
// and optionally an arm down to the bottom border.
BgrImage flat_hand(int w, int h, bool arm, Vec2* tip) {
  BgrImage img = plain(w, h);
  const double px = w * 0.45, py = h * 0.6;
  paint_disc(img, px, py, 40);
  paint_rect(img, int(px) + 5, int(py) - 120, int(px) + 27, int(py) - 20);
  paint_disc(img, px + 15.5, py - 120, 11);
  if (arm) paint_rect(img, int(px) - 35, int(py), int(px) + 35, h);
  *tip = {px + 15.5, py - 131};
  return img;
}

}  // namespace

TEST(Fingertip, FindsThePointingFingerOfAFlatHand) {
  for (bool arm : {false, true}) {
    Vec2 tip;
    const BgrImage img = flat_hand(640, 480, arm, &tip);
    FingertipFinder f;
    FingertipParams p;
    const ViewResult r = f.find(img.view(), {}, p);
    ASSERT_EQ(r.status, ViewStatus::found) << "arm " << arm;
    EXPECT_LT(norm(r.tip - tip), 1.5) << "arm " << arm << ": " << r.tip.x << "," << r.tip.y << " want " << tip.x << ","
                                      << tip.y;
    EXPECT_EQ(r.touches_border, arm);
    EXPECT_GE(r.candidates.size(), 1u);
    EXPECT_LE(r.candidates.size(), 5u);
    EXPECT_EQ(r.candidates.front().score, 1.0);
  }
}

// The finger's width behind the chosen tip is its 22 px; the extremity of a
// fist (a disc of radius 40 with an arm) measures as wide as the fist.
TEST(Fingertip, WidthIsTheFingersAndAFistIsWide) {
  Vec2 tip;
  const BgrImage hand = flat_hand(640, 480, true, &tip);
  FingertipFinder f;
  const ViewResult r = f.find(hand.view(), {}, {});
  ASSERT_EQ(r.status, ViewStatus::found);
  EXPECT_NEAR(r.candidates.front().width_px, 22.0, 2.0);
  BgrImage fist = plain(640, 480);
  paint_disc(fist, 288, 288, 40);
  paint_rect(fist, 253, 288, 323, 480);
  const ViewResult q = f.find(fist.view(), {}, {});
  ASSERT_EQ(q.status, ViewStatus::found);
  EXPECT_GT(q.candidates.front().width_px, 60.0);
}

TEST(Fingertip, ArmAloneAcrossTheFrameIsNotAFingertip) {
  // A band across the whole frame: every extremity is on the border.
  BgrImage img = plain(320, 240);
  paint_rect(img, 0, 100, 320, 160);
  FingertipFinder f;
  const ViewResult r = f.find(img.view(), {}, {});
  EXPECT_NE(r.status, ViewStatus::found);
}

TEST(Fingertip, HardFrames) {
  FingertipFinder f;
  // Empty frame.
  EXPECT_EQ(f.find(plain(640, 480).view(), {}, {}).status, ViewStatus::no_hand);
  // All skin: the component is the whole frame, nothing sticks out.
  BgrImage all = plain(640, 480);
  paint_rect(all, 0, 0, 640, 480);
  EXPECT_EQ(f.find(all.view(), {}, {}).status, ViewStatus::no_tip);
  // Tiny blobs only (below the minimum area).
  BgrImage tiny = plain(640, 480);
  for (int i = 0; i < 30; ++i) paint_disc(tiny, 20 + 20 * i, 100 + 7 * i, 4);
  EXPECT_EQ(f.find(tiny.view(), {}, {}).status, ViewStatus::no_hand);
  // A blob touching every border (a frame-filling cross) answers without crashing.
  BgrImage cross = plain(640, 480);
  paint_rect(cross, 0, 200, 640, 260);
  paint_rect(cross, 300, 0, 360, 480);
  const ViewResult rc = f.find(cross.view(), {}, {});
  EXPECT_TRUE(rc.status == ViewStatus::no_tip || rc.status == ViewStatus::found);
  for (const TipCandidate& c : rc.candidates) {
    EXPECT_GT(c.px.x, 2);
    EXPECT_GT(c.px.y, 2);
    EXPECT_LT(c.px.x, 637);
    EXPECT_LT(c.px.y, 477);
  }
  // Odd image sizes, a 1x1 image and a zero-size view.
  for (auto [w, h] : {std::pair{641, 479}, std::pair{643, 481}, std::pair{1, 1}, std::pair{3, 2}}) {
    Vec2 tip;
    const BgrImage img = w > 100 ? flat_hand(w, h, true, &tip) : plain(w, h);
    const ViewResult r = f.find(img.view(), {}, {});
    if (w > 100) {
      ASSERT_EQ(r.status, ViewStatus::found) << w << "x" << h;
      EXPECT_LT(norm(r.tip - tip), 2.0) << w << "x" << h;
    } else {
      EXPECT_NE(r.status, ViewStatus::found);
    }
  }
  EXPECT_EQ(f.find(ImageView{}, {}, {}).status, ViewStatus::no_hand);
}

TEST(Fingertip, RoiAgreesWithTheFullFrameAndFallsBack) {
  Vec2 tip;
  const BgrImage img = flat_hand(640, 480, true, &tip);
  FingertipFinder f;
  FingertipParams p;
  const ViewResult full = f.find(img.view(), {}, p);
  const ViewResult roi = f.find(img.view(), {}, p, Vec2{tip.x + 10, tip.y + 15});
  ASSERT_EQ(roi.status, ViewStatus::found);
  EXPECT_TRUE(roi.used_roi);
  EXPECT_LT(norm(roi.tip - full.tip), 0.5);
  // A hint far from the hand: the ROI finds nothing and the full frame answers.
  const ViewResult far = f.find(img.view(), {}, p, Vec2{600, 20});
  ASSERT_EQ(far.status, ViewStatus::found);
  EXPECT_FALSE(far.used_roi);
  EXPECT_LT(norm(far.tip - full.tip), 1e-9);
}

TEST(Fingertip, YuyvPathFindsTheSameTip) {
  Rig rig;
  synth::HandPose pose;
  pose.arm = true;
  const synth::StereoFrame frame = synth::render_stereo(rig, pose, {});
  const YuyvImage yuyv = bgr_to_yuyv(frame.image[0].view());
  FingertipFinder f;
  const ViewResult a = f.find(frame.image[0].view(), {}, {});
  const ViewResult b = f.find(yuyv.view(), {}, {});
  ASSERT_EQ(a.status, ViewStatus::found);
  ASSERT_EQ(b.status, ViewStatus::found);
  EXPECT_LT(norm(a.tip - b.tip), 1.0);
  EXPECT_LT(norm(a.tip - *frame.tip_px[0]), 2.0);
}

// The default edges follow the view's chroma: luma for a view decoded from
// a lossy codec, chroma for exact colour (4:2:2 included); an explicit choice
// holds whatever the view says.
TEST(Fingertip, AutomaticEdgesFollowTheViewsChroma) {
  using lippmann::common::ChromaFidelity;
  BgrImage img(4, 4);
  EXPECT_EQ(edge_signal_for(EdgeSignal::automatic, img.view()), EdgeSignal::chroma);
  EXPECT_EQ(edge_signal_for(EdgeSignal::automatic, img.view(ChromaFidelity::half_width)), EdgeSignal::chroma);
  EXPECT_EQ(edge_signal_for(EdgeSignal::automatic, img.view(ChromaFidelity::lossy)), EdgeSignal::luma);
  EXPECT_EQ(edge_signal_for(EdgeSignal::chroma, img.view(ChromaFidelity::lossy)), EdgeSignal::chroma);
  EXPECT_EQ(edge_signal_for(EdgeSignal::luma, img.view()), EdgeSignal::luma);

  // On a rendered finger (shaded toward its sides, so its luma and chroma
  // edges differ) the default finds chroma's tip on a clean view and luma's
  // on the same pixels marked lossy.
  Rig rig;
  synth::HandPose pose;
  pose.arm = true;
  const synth::StereoFrame frame = synth::render_stereo(rig, pose, {});
  FingertipFinder f;
  FingertipParams chroma, luma;
  chroma.edge_signal = EdgeSignal::chroma;
  luma.edge_signal = EdgeSignal::luma;
  const Vec2 on_chroma = f.find(frame.image[0].view(), {}, chroma).tip;
  const Vec2 on_luma = f.find(frame.image[0].view(), {}, luma).tip;
  ASSERT_GT(norm(on_chroma - on_luma), 1e-3);
  EXPECT_LT(norm(f.find(frame.image[0].view(), {}, {}).tip - on_chroma), 1e-9);
  EXPECT_LT(norm(f.find(frame.image[0].view(ChromaFidelity::lossy), {}, {}).tip - on_luma), 1e-9);
}

TEST(Tracker, StatusesOfTheHardPairs) {
  Rig rig;
  TrackerConfig cfg;
  StereoTracker tracker(rig, cfg);
  synth::HandPose pose;
  pose.arm = true;
  const synth::StereoFrame frame = synth::render_stereo(rig, pose, {});
  // Before it has seen the room, the tracker reports no tip.
  StereoResult r = tracker.track(frame.image[0].view(), frame.image[1].view());
  EXPECT_EQ(r.status, TrackStatus::learning);
  EXPECT_FALSE(r.tip_mm.has_value());
  const synth::StereoFrame room = lippmann::test::learn_room(tracker);
  const BgrImage& empty = room.image[1];

  r = tracker.track(frame.image[0].view(), frame.image[1].view());
  ASSERT_EQ(r.status, TrackStatus::ok);
  EXPECT_LT(norm(*r.tip_mm - frame.tip_mm), 8.0);
  EXPECT_GE(r.track_us, 0.0);

  r = tracker.track(frame.image[0].view(), empty.view());  // one camera without a hand
  EXPECT_EQ(r.status, TrackStatus::one_view);
  EXPECT_FALSE(r.tip_mm.has_value());
  EXPECT_TRUE(r.left_px.has_value());
  EXPECT_FALSE(r.right_px.has_value());

  r = tracker.track(empty.view(), empty.view());
  EXPECT_EQ(r.status, TrackStatus::no_hand);

  // Identical images: zero disparity on a convergent rig meets at the crossing
  // of the axes only for the centre column; in general the rays do not agree.
  r = tracker.track(frame.image[0].view(), frame.image[0].view());
  EXPECT_NE(r.status, TrackStatus::one_view);
  if (r.status == TrackStatus::ok) {
    EXPECT_TRUE(finite(*r.tip_mm));
  } else {
    EXPECT_FALSE(r.tip_mm.has_value());
  }

  // Wrong size for the rig.
  const BgrImage small = plain(320, 240);
  EXPECT_EQ(tracker.track(small.view(), small.view()).status, TrackStatus::invalid_input);
}

TEST(Tracker, RoiFollowsAMovingHand) {
  Rig rig;
  StereoTracker tracker(rig, {});
  lippmann::test::learn_room(tracker);
  int roi_frames = 0;
  for (int i = 0; i < 6; ++i) {
    synth::HandPose pose;
    pose.arm = true;
    pose.tip_mm = {20.0 + 8 * i, 450, 40};
    const synth::StereoFrame frame = synth::render_stereo(rig, pose, {});
    const StereoResult r = tracker.track(frame.image[0].view(), frame.image[1].view());
    ASSERT_EQ(r.status, TrackStatus::ok) << i;
    EXPECT_LT(norm(*r.tip_mm - frame.tip_mm), 8.0) << i;
    roi_frames += r.left_roi && r.right_roi;
  }
  EXPECT_EQ(roi_frames, 5);  // all but the first
}

// A finger that creeps sideways and toward the cameras by hundredths of a
// millimetre: its depth must creep too, not jump. The mask's contour is whole
// pixels, so a tip centred on it moves by half a pixel at a time, one pixel
// of disparity, about 2 mm in depth at 450 mm; centred on the colour edges of
// the finger's sides it moves continuously. Measured (docs/vision.md,
// Sub-pixel refinement): the depth error's spread about its mean over the
// creep is 0.5 to 0.7 mm in BGR, 0.5 to 0.8 mm in YUYV, against 1.1 to 1.9 mm
// for the contour's centre; the bound is 1.2 mm.
TEST(Tracker, AFingerCreepingByHundredthsOfAMillimetreCreepsInDepth) {
  Rig rig;
  for (const bool yuyv : {false, true})
    for (const Vec3 dir : {Vec3{1, 0, 0}, Vec3{0, -1, 0}}) {
      StereoTracker tracker(rig, {});
      synth::SynthEffects fx;
      fx.noise_sigma = 2;
      synth::HandPose none;
      none.present = false;
      const synth::StereoFrame room = synth::render_stereo(rig, none, fx);
      if (yuyv)
        tracker.learn_background(bgr_to_yuyv(room.image[0].view()).view(), bgr_to_yuyv(room.image[1].view()).view());
      else
        tracker.learn_background(room.image[0].view(), room.image[1].view());
      std::vector<double> depth_error;
      for (int i = 0; i < 20; ++i) {
        synth::HandPose pose;
        pose.tip_mm = pose.tip_mm + (0.1 * i) * dir;
        fx.noise_seed = std::uint32_t(i + 1);
        const synth::StereoFrame f = synth::render_stereo(rig, pose, fx);
        const StereoResult r =
            yuyv ? tracker.track(bgr_to_yuyv(f.image[0].view()).view(), bgr_to_yuyv(f.image[1].view()).view())
                 : tracker.track(f.image[0].view(), f.image[1].view());
        ASSERT_EQ(r.status, TrackStatus::ok) << i;
        depth_error.push_back(r.tip_mm->y - f.tip_mm.y);  // rig y: away from the cameras
      }
      double mean = 0, spread = 0;
      for (const double e : depth_error) mean += e / double(depth_error.size());
      for (const double e : depth_error) spread += (e - mean) * (e - mean) / double(depth_error.size());
      spread = std::sqrt(spread);
      std::cout << (yuyv ? "YUYV" : "BGR") << " creep along (" << dir.x << ", " << dir.y << ", " << dir.z
                << "): depth error mean " << mean << " mm, spread " << spread << " mm\n";
      EXPECT_LT(spread, 1.2) << (yuyv ? "YUYV" : "BGR") << " along " << dir.x << " " << dir.y;
      EXPECT_LT(std::abs(mean), 3.0);
    }
}
