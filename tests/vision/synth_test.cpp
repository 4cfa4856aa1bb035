// The synthetic stereo rig: exact ground truth, effects computed only when
// declared, lens distortion described by the returned rig.

#include <gtest/gtest.h>

#include "synth/hand.h"
#include "synth/sets.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

bool is_skin_px(const BgrImage& img, Vec2 p) {
  const std::uint8_t* q = img.at(int(std::lround(p.x)), int(std::lround(p.y)));
  const int cb = chroma_cb(q[2], q[1], q[0]), cr = chroma_cr(q[2], q[1], q[0]);
  const SkinParams s;
  return cb >= s.cb_min && cb <= s.cb_max && cr >= s.cr_min && cr <= s.cr_max;
}

}  // namespace

TEST(Synth, GroundTruthTipIsAtTheEndOfTheSilhouette) {
  const Rig rig;
  synth::HandPose pose;
  const synth::StereoFrame f = synth::render_stereo(rig, pose, {});
  for (int c = 0; c < 2; ++c) {
    ASSERT_TRUE(f.tip_px[std::size_t(c)].has_value());
    const Vec2 tip = *f.tip_px[std::size_t(c)];
    // Pointing up: 2 px below the tip is finger, 2 px above is background.
    EXPECT_TRUE(is_skin_px(f.image[std::size_t(c)], {tip.x, tip.y + 2}));
    EXPECT_FALSE(is_skin_px(f.image[std::size_t(c)], {tip.x, tip.y - 2}));
  }
  EXPECT_EQ(norm(f.tip_mm - pose.tip_mm), 0.0);
  EXPECT_TRUE(synth::hand_inside_images(rig, pose, 4));
}

TEST(Synth, EffectsAreOnlyComputedWhenDeclared) {
  const Rig rig;
  synth::HandPose pose;
  synth::SynthEffects a, b;
  b.noise_seed = 99;  // no noise declared: the seed changes nothing
  EXPECT_EQ(synth::render_stereo(rig, pose, a).image[0].pixels, synth::render_stereo(rig, pose, b).image[0].pixels);
  a.noise_sigma = b.noise_sigma = 3;
  EXPECT_NE(synth::render_stereo(rig, pose, a).image[0].pixels, synth::render_stereo(rig, pose, b).image[0].pixels);
  synth::SynthEffects blur;
  blur.motion_blur_px = 6;
  EXPECT_NE(synth::render_stereo(rig, pose, blur).image[0].pixels, synth::render_stereo(rig, pose, {}).image[0].pixels);
}

TEST(Synth, DistortedImagesTrackThroughTheirCalibratedRig) {
  const Rig rig;
  synth::HandPose pose;
  pose.arm = true;
  pose.tip_mm = {-30, 420, 75};  // off-centre, where the distortion moves pixels by several px
  synth::SynthEffects fx;
  fx.distortion = {-0.25, 0.08, 0, 0, 0};
  const synth::StereoFrame f = synth::render_stereo(rig, pose, fx);
  ASSERT_EQ(f.rig.model, Rig::Model::calibrated);
  // One still pair: colour and geometry alone (no room to learn a background from).
  TrackerConfig still;
  still.background.enabled = false;
  StereoTracker tracker(f.rig, still);
  const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
  ASSERT_EQ(r.status, TrackStatus::ok);
  EXPECT_LT(norm(*r.tip_mm - f.tip_mm), 5.0);
  EXPECT_LT(norm(*r.left_px - *f.tip_px[0]), 1.5);
  // The undistorted model misreads the same images.
  StereoTracker wrong(rig, still);
  const StereoResult w = wrong.track(f.image[0].view(), f.image[1].view());
  if (w.tip_mm) {
    EXPECT_GT(norm(*w.tip_mm - f.tip_mm), norm(*r.tip_mm - f.tip_mm) + 3.0);
  }
}

TEST(Synth, ThumbIsACandidateButTheIndexIsChosen) {
  const Rig rig;
  synth::HandPose pose;
  pose.thumb_out = true;
  pose.arm = true;
  const synth::StereoFrame f = synth::render_stereo(rig, pose, {});
  FingertipFinder finder;
  const ViewResult v = finder.find(f.image[0].view(), {}, {});
  ASSERT_EQ(v.status, ViewStatus::found);
  ASSERT_GE(v.candidates.size(), 2u);
  EXPECT_LT(norm(v.tip - *f.tip_px[0]), 1.5);
  for (std::size_t i = 1; i < v.candidates.size(); ++i) EXPECT_LT(v.candidates[i].score, 1.0);
}

TEST(Synth, SequencesAreReproducibleAndKeepTheHandInView) {
  const Rig rig;
  for (synth::SynthSet set : {synth::SynthSet::easy, synth::SynthSet::arm, synth::SynthSet::hard}) {
    const auto a = synth::synth_sequence(rig, set, synth::SynthPath::random, 40, 11);
    const auto b = synth::synth_sequence(rig, set, synth::SynthPath::random, 40, 11);
    ASSERT_EQ(a.size(), 40u);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(norm(a[i].pose.tip_mm - b[i].pose.tip_mm), 0.0);
      EXPECT_TRUE(synth::hand_inside_images(rig, a[i].pose, 4)) << to_string(set) << " " << i;
      EXPECT_EQ(a[i].pose.arm, set != synth::SynthSet::easy);
    }
  }
}

TEST(Synth, OneViewAndTheCachedWallDrawTheSamePixels) {
  const Rig rig;
  synth::HandPose pose;
  pose.tip_mm = {20, 430, 60};
  synth::SynthEffects fx;
  fx.clutter_rects = 6;  // a wall with something on it, so a wrong copy shows
  fx.distractors = 2;
  fx.noise_sigma = 2;
  auto photo = std::make_shared<BgrImage>(64, 48);
  for (std::size_t i = 0; i < photo->pixels.size(); ++i) photo->pixels[i] = std::uint8_t(i * 7);
  fx.wall_photo = photo;
  const synth::StereoFrame both = synth::render_stereo(rig, pose, fx);

  synth::SynthEffects cached = fx;
  cached.wall = std::make_shared<const std::array<BgrImage, 2>>(synth::render_wall(rig, fx));
  for (std::size_t c = 0; c < 2; ++c) {
    synth::SynthEffects one = cached;
    one.views = {c == 0, c == 1};
    const synth::StereoFrame f = synth::render_stereo(rig, pose, one);
    EXPECT_EQ(f.image[c].pixels, both.image[c].pixels) << "camera " << c;
    EXPECT_TRUE(f.image[1 - c].pixels.empty());
    ASSERT_TRUE(f.tip_px[1 - c]);  // the view left out still has its truth
    EXPECT_EQ(norm(*f.tip_px[1 - c] - *both.tip_px[1 - c]), 0.0);
  }
  // No hand: the cached wall is the whole picture.
  synth::HandPose nobody;
  nobody.present = false;
  cached.distractors = 0;
  fx.distractors = 0;
  EXPECT_EQ(synth::render_stereo(rig, nobody, cached).image[1].pixels,
            synth::render_stereo(rig, nobody, fx).image[1].pixels);
  // A wall cached for other images is refused, not copied.
  Rig small = rig;
  small.width_px = 320;
  small.height_px = 240;
  small.cx_px = 159.5;
  small.cy_px = 119.5;
  EXPECT_THROW(synth::render_stereo(small, pose, cached), std::invalid_argument);
}
