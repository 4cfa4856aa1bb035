// Effects: what a scene needs is inferred, and an effect left out costs its
// code path but shows when a scene needs it.

#include "render/effects.h"

#include <gtest/gtest.h>

#include "render/cpu_renderer.h"
#include "test_helpers.h"

namespace lippmann::render {
namespace {

using test::make_layer;
using test::solid_image;

bool has(const std::vector<EffectNote>& n, const std::string& e) {
  for (const auto& x : n)
    if (x.effect == e) return true;
  return false;
}

Scene side_by_side() {
  // Two small layers at the same depth far apart: no display ray meets both.
  Scene s;
  s.layers.push_back(make_layer("left", solid_image(8, 8, 255, 0, 0), 5.0, 10.0, 10.0, -50.0, 0.0));
  s.layers.push_back(make_layer("right", solid_image(8, 8, 0, 0, 255), 5.0, 10.0, 10.0, 50.0, 0.0));
  return s;
}

TEST(Effects, NonOverlappingOpaqueLayersNeedNothing) {
  const auto needs = needed_effects(side_by_side());
  EXPECT_TRUE(needs.empty());
  EXPECT_EQ(effects_from_needs(needs), Effects{});
}

TEST(Effects, OverlapInSomeViewNeedsOcclusion) {
  Scene s = side_by_side();
  s.layers[1].center_x_mm = -45.0;  // 5 mm apart: rays from neighbouring lenses meet both
  s.layers[1].depth_mm = -5.0;
  const auto needs = needed_effects(s);
  ASSERT_TRUE(has(needs, "occlusion"));
  EXPECT_NE(needs[0].reason.find("'left'"), std::string::npos);
  EXPECT_NE(needs[0].reason.find("'right'"), std::string::npos);
}

TEST(Effects, InteractiveLayerNeedsOcclusionBecauseItCanMove) {
  Scene s = side_by_side();
  s.layers[0].interactive = true;
  EXPECT_TRUE(has(needed_effects(s), "occlusion"));
}

TEST(Effects, TransparencyNeedsAlphaAndViewerDistanceIsDetected) {
  Scene s = side_by_side();
  s.layers[0].image = solid_image(8, 8, 255, 0, 0, 254);
  s.display.viewer_distance_mm = 600.0;
  const auto needs = needed_effects(s);
  EXPECT_TRUE(has(needs, "alpha"));
  EXPECT_TRUE(has(needs, "viewer_distance"));
  EXPECT_FALSE(has(needs, "occlusion"));
  const Effects e = effects_from_needs(needs);
  EXPECT_TRUE(e.alpha && e.viewer_distance && !e.occlusion);
}

TEST(Effects, MissingEffectsAreReported) {
  Scene s = side_by_side();
  s.layers[0].interactive = true;
  Effects declared;
  declared.alpha = true;
  const auto missing = missing_effects(needed_effects(s), declared);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].effect, "occlusion");
}

TEST(Effects, WithoutOcclusionNonOverlappingSceneRendersTheSame) {
  const Scene s = side_by_side();
  Effects with;
  with.occlusion = true;
  CpuRenderer a(s, with), b(s, Effects{});
  a.render();
  b.render();
  EXPECT_EQ(a.frame().pixels, b.frame().pixels);
}

TEST(Effects, LeavingOutANeededEffectChangesTheImage) {
  // Overlapping layers without occlusion are added, not hidden: the warning
  // at load time is about a visible error.
  Scene s;
  s.layers.push_back(make_layer("front", solid_image(8, 8, 200, 0, 0), 10.0, 40.0, 40.0));
  s.layers.push_back(make_layer("back", solid_image(8, 8, 0, 0, 200), -10.0, 200.0, 200.0));
  Effects occl;
  occl.occlusion = true;
  CpuRenderer a(s, occl), b(s, Effects{});
  a.render();
  b.render();
  const std::uint8_t* pa = a.frame().at(512, 384);
  const std::uint8_t* pb = b.frame().at(512, 384);
  EXPECT_EQ(pa[0], 200);
  EXPECT_EQ(pa[2], 0);    // the back layer is hidden
  EXPECT_EQ(pb[2], 200);  // added through the front one
  // Alpha left out: a half-transparent layer becomes opaque.
  s.layers[0].image = solid_image(8, 8, 200, 0, 0, 128);
  Effects alpha = occl;
  alpha.alpha = true;
  CpuRenderer c(s, alpha), d(s, occl);
  c.render();
  d.render();
  EXPECT_GT(c.frame().at(512, 384)[2], 90);  // back shows through
  EXPECT_EQ(d.frame().at(512, 384)[2], 0);
}

}  // namespace
}  // namespace lippmann::render
