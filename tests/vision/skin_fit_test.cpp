// Renewing the skin model from the user's hand (vision/skin_fit.h): under a
// warm or cool light the default box loses most of the hand and the renewed
// box gets it back; a background object the default box takes for skin is
// left out by the renewed one; a skin-coloured region larger than a finger,
// too few pixels, a box wider than one hand, and NaN or off-image tips are
// each answered with a status, never a box outside the plausible region.

#include "vision/skin_fit.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "synth/hand.h"
#include "tests/vision/hand_truth.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

bool in_box(const SkinParams& b, const Ycbcr& c) {
  return c.cb >= b.cb_min && c.cb <= b.cb_max && c.cr >= b.cr_min && c.cr <= b.cr_max;
}

using HandView = test::HandTruth;
HandView hand_view(const synth::HandPose& pose, const synth::SynthEffects& fx) {
  return test::render_with_truth(Rig{}, pose, fx);
}

/// Fraction of the hand's pixels (left view) that the box calls skin.
double hand_coverage(const HandView& v, const SkinParams& box) {
  const BgrImage& img = v.frame.image[0];
  long n = 0, in = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (!v.hand[0][std::size_t(y) * std::size_t(img.width) + std::size_t(x)]) continue;
      ++n;
      in += in_box(box, pixel_ycbcr(img.view(), x, y));
    }
  return n ? double(in) / double(n) : 0;
}

// One still pair: the colour box alone decides (no room to learn a background from).
TrackerConfig still_pair(const SkinParams& box) {
  TrackerConfig tc;
  tc.skin = box;
  tc.background.enabled = false;
  return tc;
}

double tip_error_mm(const synth::StereoFrame& f, const SkinParams& box) {
  StereoTracker tracker(f.rig, still_pair(box));
  const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
  return r.status == TrackStatus::ok ? norm(*r.tip_mm - f.tip_mm) : std::numeric_limits<double>::infinity();
}

std::vector<synth::HandPose> a_few_poses() {
  std::vector<synth::HandPose> poses(3);
  poses[1].tip_mm = poses[0].tip_mm + Vec3{-25, 10, 15};
  poses[2].tip_mm = poses[0].tip_mm + Vec3{20, -15, -10};
  return poses;
}

/// Samples several poses from the tips the tracker (with `box`) reports, as
/// the daemon does during a calibration; returns the fit.
SkinFit fit_from_tracked_tips(const synth::SynthEffects& fx, const SkinParams& box) {
  SkinSampler sampler(box);
  for (const synth::HandPose& pose : a_few_poses()) {
    const synth::StereoFrame f = hand_view(pose, fx).frame;
    StereoTracker tracker(f.rig, still_pair(box));
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    if (r.left_px) sampler.add(f.image[0].view(), *r.left_px);
    if (r.right_px) sampler.add(f.image[1].view(), *r.right_px);
  }
  return sampler.fit();
}

void expect_plausible(const SkinParams& b, const SkinFitParams& p = {}) {
  EXPECT_LE(b.cb_min, b.cb_max);
  EXPECT_LE(b.cr_min, b.cr_max);
  EXPECT_GE(b.cb_min, p.plausible.cb_min);
  EXPECT_LE(b.cb_max, p.plausible.cb_max);
  EXPECT_GE(b.cr_min, p.plausible.cr_min);
  EXPECT_LE(b.cr_max, p.plausible.cr_max);
}

}  // namespace

TEST(SkinFit, PixelChromaIsTheSegmentationsOwnForBgrAndYuyv) {
  std::mt19937 rng(5);
  BgrImage img(64, 16);
  for (auto& v : img.pixels) v = std::uint8_t(rng());
  const YuyvImage yuyv = bgr_to_yuyv(img.view());
  const SkinParams box{90, 140, 120, 170, 1, 1};
  for (const ImageView& view : {img.view(), yuyv.view()}) {
    Mask m;
    classify_skin(view, {0, 0, view.width, view.height}, box, m);
    int skin = 0;
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x) {
        ASSERT_EQ(in_box(box, pixel_ycbcr(view, x, y)), m.row(y)[x] != 0) << x << "," << y;
        skin += m.row(y)[x];
      }
    EXPECT_GT(skin, 20);  // both outcomes occur
    EXPECT_LT(skin, view.width * view.height - 20);
  }
  // YUYV: the pixel's own luma, the pair's chroma.
  const Ycbcr a = pixel_ycbcr(yuyv.view(), 6, 3), b = pixel_ycbcr(yuyv.view(), 7, 3);
  EXPECT_EQ(a.cb, b.cb);
  EXPECT_EQ(a.cr, b.cr);
  EXPECT_EQ(b.y, yuyv.pixels[std::size_t(3 * 64 + 6) * 2 + 2]);
}

TEST(SkinFit, AWarmOrCoolLightLosesTheHandAndTheRenewedBoxGetsItBack) {
  struct Light {
    const char* name;
    std::array<double, 3> rgb;
  };
  for (const Light& light : {Light{"warm", {1.25, 1.0, 0.7}}, Light{"cool", {0.85, 1.0, 1.25}}}) {
    SCOPED_TRACE(light.name);
    synth::SynthEffects fx;
    fx.light_rgb = light.rgb;
    fx.noise_sigma = 2;
    const SkinParams def;
    const SkinFit fit = fit_from_tracked_tips(fx, def);
    ASSERT_EQ(fit.status, SkinFitStatus::ok) << fit.message;
    expect_plausible(fit.skin);
    EXPECT_LT(fit.inside_current, 0.8) << fit.message;  // the old box missed much of what was sampled
    const HandView v = hand_view(synth::HandPose{}, fx);
    const double before = hand_coverage(v, def), after = hand_coverage(v, fit.skin);
    const double err_before = tip_error_mm(v.frame, def), err_after = tip_error_mm(v.frame, fit.skin);
    std::cout << "[ measured ] " << light.name << " light: hand pixels seen " << before << " -> " << after
              << ", tip error " << err_before << " -> " << err_after << " mm; " << fit.message << "\n";
    EXPECT_LT(before, 0.8);
    EXPECT_GT(after, 0.99);
    EXPECT_LT(err_after, 1.0);
    EXPECT_LT(err_after, err_before);
    // Untouched: the median and the minimum area.
    EXPECT_EQ(fit.skin.median_px, def.median_px);
    EXPECT_EQ(fit.skin.min_area_px, def.min_area_px);
  }
}

TEST(SkinFit, ABackgroundObjectTheDefaultBoxCallsSkinIsLeftOut) {
  // An orange box on the wall, away from the hand: Cb ~ 86, Cr ~ 168, inside
  // the default box, outside this hand's chroma.
  synth::SynthEffects fx;
  fx.noise_sigma = 2;
  HandView v = hand_view(synth::HandPose{}, fx);
  BgrImage& img = v.frame.image[0];
  const int x0 = 20, y0 = 20, x1 = 120, y1 = 90;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      ASSERT_FALSE(v.hand[0][std::size_t(y) * std::size_t(img.width) + std::size_t(x)]);
      std::uint8_t* p = img.at(x, y);
      p[0] = 80;
      p[1] = 140;
      p[2] = 210;
    }
  const SkinParams def;
  auto object_coverage = [&](const SkinParams& box) {
    long in = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) in += in_box(box, pixel_ycbcr(img.view(), x, y));
    return double(in) / double((x1 - x0) * (y1 - y0));
  };
  ASSERT_GT(object_coverage(def), 0.99);
  SkinFitParams p;
  p.min_samples = 500;
  SkinSampler sampler(def, p);
  for (std::size_t c = 0; c < 2; ++c) ASSERT_GT(sampler.add(v.frame.image[c].view(), *v.frame.tip_px[c]), 300);
  const SkinFit fit = sampler.fit();
  ASSERT_EQ(fit.status, SkinFitStatus::ok) << fit.message;
  EXPECT_LT(object_coverage(fit.skin), 0.01) << fit.message;
  EXPECT_GT(hand_coverage(v, fit.skin), 0.99) << fit.message;
  // The box is narrower than the default: fewer things in a room are "skin".
  EXPECT_LT((fit.skin.cb_max - fit.skin.cb_min) * (fit.skin.cr_max - fit.skin.cr_min),
            (def.cb_max - def.cb_min) * (def.cr_max - def.cr_min));
}

TEST(SkinFit, ASkinColouredRegionLargerThanAFingerIsNotLearned) {
  // A wall of skin colour: the whole window around the "tip" would be sampled.
  BgrImage wall(160, 120);
  for (std::size_t i = 0; i < wall.pixels.size(); i += 3) {
    wall.pixels[i] = 140;
    wall.pixels[i + 1] = 172;
    wall.pixels[i + 2] = 224;
  }
  SkinSampler sampler(SkinParams{});
  EXPECT_EQ(sampler.add(wall.view(), {80, 60}), 0);
  EXPECT_EQ(sampler.views_rejected(), 1);
  EXPECT_EQ(sampler.samples(), 0);
  const SkinFit fit = sampler.fit();
  EXPECT_EQ(fit.status, SkinFitStatus::too_few_samples);
  EXPECT_NE(fit.message.find("larger than a finger"), std::string::npos) << fit.message;
  EXPECT_EQ(fit.skin.cb_min, SkinParams{}.cb_min);  // the current box is handed back
}

TEST(SkinFit, ASampleWiderThanOneHandIsRefused) {
  // A finger-sized stripe (12 px wide, 40 long) half of one chroma, half of a
  // very different one (both within the widened search box).
  BgrImage img(200, 200);
  auto paint = [&](int x, int y, std::array<std::uint8_t, 3> rgb) {
    std::uint8_t* p = img.at(x, y);
    p[0] = rgb[2];
    p[1] = rgb[1];
    p[2] = rgb[0];
  };
  const std::array<std::uint8_t, 3> orange{230, 140, 60}, pink{200, 150, 190};
  // On black (too dark to be sampled), inside the 81 x 81 window around the tip.
  for (int y = 100; y < 140; ++y)
    for (int x = 94; x < 106; ++x) paint(x, y, y < 120 ? orange : pink);
  SkinFitParams p;
  p.min_samples = 100;
  SkinSampler sampler(SkinParams{}, p);
  const Ycbcr o = pixel_ycbcr(img.view(), 100, 110), k = pixel_ycbcr(img.view(), 100, 130);
  ASSERT_GT(std::abs(o.cb - k.cb), p.max_width) << o.cb << " " << k.cb;
  EXPECT_EQ(sampler.add(img.view(), {100, 100}), 12 * 40);
  const SkinFit fit = sampler.fit();
  EXPECT_EQ(fit.status, SkinFitStatus::too_wide) << fit.message;
  EXPECT_NE(fit.message.find("wider than one hand"), std::string::npos) << fit.message;
}

TEST(SkinFit, NanOffImageAndEmptyInputsAddNothing) {
  const synth::StereoFrame f = synth::render_stereo(Rig{}, synth::HandPose{}, {});
  SkinSampler sampler(SkinParams{});
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Vec2 tip :
       {Vec2{nan, 10}, Vec2{10, inf}, Vec2{-1e300, 5}, Vec2{5, 1e300}, Vec2{-3, -3}, Vec2{double(f.image[0].width), 0}})
    EXPECT_EQ(sampler.add(f.image[0].view(), tip), 0) << tip.x << "," << tip.y;
  EXPECT_EQ(sampler.add(ImageView{}, {1, 1}), 0);
  // On the wall, not on the hand: nothing is skin there.
  EXPECT_EQ(sampler.add(f.image[0].view(), {5, 5}), 0);
  const SkinFit fit = sampler.fit();
  EXPECT_EQ(fit.status, SkinFitStatus::too_few_samples);
  EXPECT_EQ(fit.samples, 0);
  EXPECT_EQ(fit.inside_current, 0);
  EXPECT_NE(fit.message.find("only 0 hand pixels"), std::string::npos) << fit.message;
}

RC_GTEST_PROP(SkinFitProperty, AnyImageAnyTipAnyCurrentBoxGivesAPlausibleBoxOrAStatus, ()) {
  const int w = *rc::gen::inRange(1, 160), h = *rc::gen::inRange(1, 120);
  BgrImage img(w, h);
  // Blocks of random, mostly skin-like colour, so that connected regions of
  // all sizes and chroma spreads occur.
  const int block = *rc::gen::inRange(1, 12);
  std::mt19937 rng(*rc::gen::arbitrary<std::uint32_t>());
  for (int by = 0; by < h; by += block)
    for (int bx = 0; bx < w; bx += block) {
      const auto r = std::uint8_t(150 + rng() % 106), g = std::uint8_t(90 + rng() % 100),
                 b = std::uint8_t(60 + rng() % 110);
      for (int y = by; y < std::min(h, by + block); ++y)
        for (int x = bx; x < std::min(w, bx + block); ++x) {
          std::uint8_t* p = img.at(x, y);
          p[0] = b;
          p[1] = g;
          p[2] = r;
        }
    }
  // Any box: usually near the default, sometimes anywhere (even empty of skin).
  SkinParams current;
  if (*rc::gen::inRange(0, 4) == 0) {
    current.cb_min = *rc::gen::inRange(0, 256);
    current.cb_max = *rc::gen::inRange(current.cb_min, 256);
    current.cr_min = *rc::gen::inRange(0, 256);
    current.cr_max = *rc::gen::inRange(current.cr_min, 256);
  } else {
    current.cb_min = std::clamp(current.cb_min + *rc::gen::inRange(-20, 21), 0, 255);
    current.cb_max = std::clamp(current.cb_min + *rc::gen::inRange(0, 70), 0, 255);
    current.cr_min = std::clamp(current.cr_min + *rc::gen::inRange(-20, 21), 0, 255);
    current.cr_max = std::clamp(current.cr_min + *rc::gen::inRange(0, 70), 0, 255);
  }
  SkinFitParams p;
  p.min_samples = *rc::gen::inRange(1, 200);
  p.radius_px = *rc::gen::inRange(1, 60);
  SkinSampler sampler(current, p);
  const int adds = *rc::gen::inRange(1, 5);
  for (int i = 0; i < adds; ++i) {
    const Vec2 tip{*rc::gen::inRange(-10, w + 10) + 0.25, *rc::gen::inRange(-10, h + 10) - 0.25};
    const int n = sampler.add(img.view(), tip);
    RC_ASSERT(n >= 0);
    RC_ASSERT(double(n) <= p.max_fill * double(2 * p.radius_px + 1) * double(2 * p.radius_px + 1));
  }
  const SkinFit fit = sampler.fit();
  RC_TAG(to_string(fit.status));
  RC_ASSERT(fit.samples == sampler.samples());
  RC_ASSERT(fit.inside_current >= 0.0);
  RC_ASSERT(fit.inside_current <= 1.0);
  RC_ASSERT(!fit.message.empty());
  if (fit.status == SkinFitStatus::ok) {
    const SkinParams& b = fit.skin;
    RC_ASSERT(b.cb_min >= p.plausible.cb_min);
    RC_ASSERT(b.cb_max <= p.plausible.cb_max);
    RC_ASSERT(b.cr_min >= p.plausible.cr_min);
    RC_ASSERT(b.cr_max <= p.plausible.cr_max);
    RC_ASSERT(b.cb_max - b.cb_min >= p.min_width);
    RC_ASSERT(b.cr_max - b.cr_min >= p.min_width);
  } else {
    RC_ASSERT(fit.skin.cb_min == current.cb_min);
    RC_ASSERT(fit.skin.cr_max == current.cr_max);
  }
}
