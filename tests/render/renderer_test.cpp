// The fast CPU renderer against the straightforward reference, on the seed's
// display, on random displays and scenes (property), and on the hard cases.

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <array>
#include <cmath>

#include "render/cpu_renderer.h"
#include "render/effects.h"
#include "render/reference_renderer.h"
#include "test_helpers.h"

namespace lippmann::render {
namespace {

using test::make_layer;
using test::solid_image;
using test::textured_image;

Scene two_layer_scene() {
  Scene s;
  auto boat = solid_image(64, 40, 200, 60, 40, 255);
  // A transparent border makes alpha matter.
  auto img = std::make_shared<ImageRGBA8>(*boat);
  for (int r = 0; r < img->height; ++r)
    for (int c = 0; c < img->width; ++c)
      if (r < 8 || c < 8 || c > 55) img->at(c, r)[3] = std::uint8_t(c < 4 ? 0 : 128);
  s.layers.push_back(make_layer("front", img, 18.0, 36.0, 22.5));
  s.layers.push_back(make_layer("back", textured_image(172, 132, 7), -15.0, 172.0, 132.0));
  return s;
}

Effects all_effects() {
  Effects e;
  e.occlusion = true;
  e.alpha = true;
  return e;
}

// Largest difference the float fast path may show against the double reference:
// one level of rounding.
constexpr int kMaxLevels = 1;

TEST(CpuRenderer, MatchesReferenceOnTheSeedDisplay) {
  const Scene s = two_layer_scene();
  CpuRenderer r(s, all_effects());
  r.render();
  const ImageRGBA8 ref = render_reference(s, all_effects());
  EXPECT_LE(max_abs_diff_rgb(r.frame(), ref), kMaxLevels);
}

TEST(CpuRenderer, SupersamplingMatchesReference) {
  const Scene s = two_layer_scene();
  for (int n : {2, 3}) {
    Effects e = all_effects();
    e.supersample = n;
    CpuRenderer r(s, e);
    r.render();
    EXPECT_LE(max_abs_diff_rgb(r.frame(), render_reference(s, e)), kMaxLevels) << "N = " << n;
  }
}

TEST(CpuRenderer, ThreadsDoNotChangeTheResult) {
  const Scene s = two_layer_scene();
  CpuRenderer serial(s, all_effects());
  serial.render();
  // A ParallelFor that runs the tasks in reverse order, as a pool might.
  lippmann::common::ParallelFor reverse = [](int n, const lippmann::common::ParallelBody& body) {
    for (int i = n - 1; i >= 0; --i) body(i, i + 1);
  };
  CpuRenderer par(s, all_effects(), reverse);
  par.render();
  EXPECT_EQ(serial.frame().pixels, par.frame().pixels);
}

TEST(CpuRenderer, IncrementalMoveEqualsFullRender) {
  const Scene s = two_layer_scene();
  CpuRenderer r(s, all_effects());
  r.render();
  const MoveResult m = r.move_layer(0, 7.5, -4.25, 18.0);
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_GT(m.pixels_recomputed, 0);
  EXPECT_LT(m.pixels_recomputed, 1024LL * 768);  // not a full frame
  Scene moved = s;
  moved.layers[0].center_x_mm = 7.5;
  moved.layers[0].center_y_mm = -4.25;
  CpuRenderer full(moved, all_effects());
  full.render();
  EXPECT_EQ(r.frame().pixels, full.frame().pixels);
}

TEST(CpuRenderer, MoveAcrossAnotherLayerInDepthReordersOcclusion) {
  const Scene s = two_layer_scene();
  CpuRenderer r(s, all_effects());
  r.render();
  ASSERT_TRUE(r.move_layer(0, 0.0, 0.0, -20.0).ok);  // now behind the back layer
  Scene moved = s;
  moved.layers[0].depth_mm = -20.0;
  EXPECT_LE(max_abs_diff_rgb(r.frame(), render_reference(moved, all_effects())), kMaxLevels);
}

TEST(CpuRenderer, MoveRefusesNonFiniteValuesAndKeepsTheFrame) {
  const Scene s = two_layer_scene();
  CpuRenderer r(s, all_effects());
  r.render();
  const auto before = r.frame().pixels;
  for (double bad : {std::nan(""), double(INFINITY), -double(INFINITY), 1e9}) {
    const MoveResult m = r.move_layer(0, bad, 0.0, 18.0);
    EXPECT_FALSE(m.ok);
    EXPECT_FALSE(m.error.empty());
    EXPECT_FALSE(r.move_layer(0, 0.0, 0.0, bad).ok);
  }
  EXPECT_FALSE(r.move_layer(5, 0.0, 0.0, 1.0).ok);
  EXPECT_EQ(r.frame().pixels, before);
  EXPECT_EQ(r.layer(0).center_x_mm, 0.0);
}

TEST(CpuRenderer, OutsideTheLensArrayIsBlack) {
  Scene s;
  s.display.lens_nx = 10;  // 10.8 mm wide array on a 162 mm panel
  s.display.lens_ny = 10;
  s.layers.push_back(make_layer("all", solid_image(8, 8, 255, 255, 255), 5.0, 500.0, 500.0));
  CpuRenderer r(s, Effects{});
  r.render();
  EXPECT_EQ(r.frame().at(0, 0)[0], 0);
  EXPECT_EQ(r.frame().at(512, 384)[0], 255);
  EXPECT_EQ(r.frame().at(0, 0)[3], 255);
}

// Hard cases: each renders finite, documented output equal to the reference.
struct HardCase {
  const char* name;
  void (*setup)(Scene&);
};

const HardCase kHardCases[] = {
    {"layer_on_lens_plane", [](Scene& s) { s.layers[0].depth_mm = 0.0; }},
    {"layer_at_1em9_mm", [](Scene& s) { s.layers[0].depth_mm = 1e-9; }},
    {"layer_at_minus_1em9_mm", [](Scene& s) { s.layers[0].depth_mm = -1e-9; }},
    {"layer_far_beyond_range", [](Scene& s) { s.layers[1].depth_mm = -9000.0; }},
    {"one_by_one_lens_array",
     [](Scene& s) {
       s.display.lens_nx = 1;
       s.display.lens_ny = 1;
     }},
    {"panel_larger_than_array",
     [](Scene& s) {
       s.display.lens_nx = 40;
       s.display.lens_ny = 30;
     }},
    {"panel_smaller_than_array",
     [](Scene& s) {
       s.display.panel_w_px = 200;
       s.display.panel_h_px = 150;
     }},
    {"pixels_on_lens_boundaries",
     [](Scene& s) {
       // Pitch 1.0 mm lenses, 0.25 mm pixels, offset 0.125: every 4th pixel
       // centre lies exactly on a lens boundary.
       s.display.lens_pitch_mm = 1.0;
       s.display.pixel_pitch_mm = 0.25;
       s.display.panel_w_px = 400;
       s.display.panel_h_px = 300;
       s.display.panel_offset_x_mm = 0.125;
       s.display.panel_offset_y_mm = 0.125;
     }},
    {"rpii", [](Scene& s) { s.display.gap_mm = 3.3; }},
    {"tiny_lens_pitch",
     [](Scene& s) {
       s.display.lens_pitch_mm = 0.01;
       s.display.lens_nx = s.display.lens_ny = 4096;  // the most allowed (render/display.cpp)
     }},
    {"huge_lens_pitch",
     [](Scene& s) {
       s.display.lens_pitch_mm = 500.0;
       s.display.lens_nx = s.display.lens_ny = 2;
     }},
    {"pixel_larger_than_lens",
     [](Scene& s) {
       s.display.pixel_pitch_mm = 3.0;
       s.display.panel_w_px = 60;
       s.display.panel_h_px = 40;
     }},
    {"tiny_gap",
     [](Scene& s) {
       s.display.gap_mm = 1e-3;
       s.display.focal_mm = 1e-3;
     }},
    {"viewer_distance", [](Scene& s) { s.display.viewer_distance_mm = 400.0; }},
};

class HardCases : public ::testing::TestWithParam<HardCase> {};

TEST_P(HardCases, FiniteAndEqualToReference) {
  Scene s = two_layer_scene();
  GetParam().setup(s);
  ASSERT_TRUE(validate(s).empty());
  Effects e = effects_from_needs(needed_effects(s));
  e.occlusion = true;
  CpuRenderer r(s, e);
  r.render();
  const ImageRGBA8 ref = render_reference(s, e);
  EXPECT_LE(max_abs_diff_rgb(r.frame(), ref), kMaxLevels);
  for (std::size_t i = 3; i < r.frame().pixels.size(); i += 4) ASSERT_EQ(r.frame().pixels[i], 255);
}

INSTANTIATE_TEST_SUITE_P(All, HardCases, ::testing::ValuesIn(kHardCases),
                         [](const ::testing::TestParamInfo<HardCase>& p) { return std::string(p.param.name); });

TEST(CpuRenderer, LayerOnTheLensPlaneShowsOneColourPerLens) {
  // At z = 0 every ray of a lens passes through its centre: each elemental
  // image is uniform (the layer is sampled at the lens centre).
  Scene s;
  s.layers.push_back(make_layer("plane", textured_image(162, 162, 3), 0.0, 162.0, 162.0));
  CpuRenderer r(s, Effects{});
  r.render();
  const DisplayParams& d = s.display;
  int checked = 0;
  for (int row = 100; row < 110; ++row)
    for (int col = 100; col < 140; ++col) {
      const int i = lens_index_x(d, pixel_center_x_mm(d, col), false);
      const int j = lens_index_y(d, pixel_center_y_mm(d, row), false);
      const int c0 = int(std::ceil((lens_center_x_mm(d, i) - 0.54) / d.pixel_pitch_mm + 512 - 0.5));
      const int r0 = int(std::ceil(384 - (lens_center_y_mm(d, j) + 0.54) / d.pixel_pitch_mm - 0.5));
      EXPECT_EQ(r.frame().at(col, row)[0], r.frame().at(c0, r0)[0]);
      ++checked;
    }
  EXPECT_EQ(checked, 400);
}

TEST(CpuRenderer, RejectsAnInvalidScene) {
  Scene s = two_layer_scene();
  s.layers[0].depth_mm = std::nan("");
  EXPECT_THROW(CpuRenderer(s, Effects{}), std::invalid_argument);
}

// Property: on random small displays and random scenes the fast renderer
// agrees with the reference, and an incremental move equals a full render.
RC_GTEST_PROP(CpuRendererProperty, AgreesWithReferenceOnRandomScenes, ()) {
  Scene s;
  s.display.panel_w_px = *rc::gen::inRange(1, 97);
  s.display.panel_h_px = *rc::gen::inRange(1, 81);
  s.display.pixel_pitch_mm = *rc::gen::inRange(50, 400) / 1000.0;
  s.display.lens_pitch_mm = *rc::gen::inRange(100, 3000) / 1000.0;
  s.display.lens_nx = *rc::gen::inRange(1, 40);
  s.display.lens_ny = *rc::gen::inRange(1, 40);
  s.display.gap_mm = *rc::gen::inRange(500, 6000) / 1000.0;
  s.display.focal_mm = s.display.gap_mm;
  s.display.panel_offset_x_mm = *rc::gen::inRange(-2000, 2000) / 1000.0;
  const int n_layers = *rc::gen::inRange(1, 4);
  for (int k = 0; k < n_layers; ++k) {
    const int w = *rc::gen::inRange(1, 40), h = *rc::gen::inRange(1, 40);
    auto img = std::make_shared<ImageRGBA8>(*textured_image(w, h, unsigned(k + 11)));
    const bool transparent = *rc::gen::arbitrary<bool>();
    if (transparent)
      for (std::size_t i = 3; i < img->pixels.size(); i += 8) img->pixels[i] = std::uint8_t(i % 256);
    s.layers.push_back(make_layer(std::string("l").append(std::to_string(k)), img,
                                  *rc::gen::inRange(-30000, 30000) / 1000.0, *rc::gen::inRange(1000, 30000) / 1000.0,
                                  *rc::gen::inRange(1000, 30000) / 1000.0, *rc::gen::inRange(-5000, 5000) / 1000.0,
                                  *rc::gen::inRange(-5000, 5000) / 1000.0));
  }
  Effects e;
  e.occlusion = *rc::gen::arbitrary<bool>();
  e.alpha = *rc::gen::arbitrary<bool>();
  e.supersample = *rc::gen::inRange(1, 4);
  RC_PRE(validate(s).empty());
  CpuRenderer r(s, e);
  r.render();
  RC_ASSERT(max_abs_diff_rgb(r.frame(), render_reference(s, e)) <= kMaxLevels);

  const double x = *rc::gen::inRange(-8000, 8000) / 1000.0;
  const double z = *rc::gen::inRange(-30000, 30000) / 1000.0;
  RC_ASSERT(test::move_equals_full_render(r, s, e, 0, x, 0.5, z));
}

// A rotated grid's layer footprint must reach the sub-samples half a pixel
// beyond their pixel centres. It did not: on this display (found by a random
// search) pixel (44, 8), at the footprint's edge, came out black at N = 2.
// A layer past the float copies' budget is read from its image's bytes
// (issue 26: the copies made a scene hold 20 bytes a texel): the same frame,
// on the separable path and on a rotated grid, with the small layers after it
// still copied.
TEST(CpuRenderer, ALayerReadFromItsBytesRendersAsTheReference) {
  for (const double rotation : {0.0, 1.5}) {
    Scene s = two_layer_scene();
    s.display.rotation_deg = rotation;
    // 2048 x 2049 texels: 64 MiB and 32 KiB as floats, past the budget.
    s.layers.insert(s.layers.begin(), make_layer("big", textured_image(2048, 2049, 3), -30.0, 150.0, 120.0));
    ASSERT_GT(std::size_t(2048) * 2049 * 16, CpuRenderer::kFloatTextureBytes);
    CpuRenderer r(s, all_effects());
    EXPECT_LT(r.float_texture_bytes(), std::size_t(1) << 20) << "only the two small layers are copied";
    EXPECT_GT(r.float_texture_bytes(), 0u);
    r.render();
    EXPECT_LE(max_abs_diff_rgb(r.frame(), render_reference(s, all_effects())), kMaxLevels) << "rotation " << rotation;
  }
}

TEST(CpuRenderer, RotatedGridFootprintHoldsTheSubSamples) {
  Scene s;
  s.display.panel_w_px = 57;
  s.display.panel_h_px = 79;
  s.display.pixel_pitch_mm = 0.26306219875228004;
  s.display.lens_pitch_px = std::array<double, 2>{3.4160892593754233, 3.4172482153389017};
  s.display.lens_pitch_mm = 0.89634096584747069;
  s.display.rotation_deg = -1.0023739754287546;
  s.display.panel_offset_x_mm = -0.31657770283690984;
  s.display.panel_offset_y_mm = 0.31518399019095217;
  s.display.lens_nx = 17;
  s.display.lens_ny = 21;
  const double w = 16.016751003448505;
  s.layers.push_back(make_layer("l", textured_image(64, 48, 5), 21.176884691211384, w, w * 0.75, -4.541907441091432,
                                -1.5094855170215862));
  Effects e;
  e.occlusion = true;
  e.supersample = 2;
  ASSERT_TRUE(validate(s).empty());
  CpuRenderer r(s, e);
  r.render();
  const ImageRGBA8 ref = render_reference(s, e);
  EXPECT_NE(ref.at(44, 8)[0] + ref.at(44, 8)[1] + ref.at(44, 8)[2], 0) << "the pixel sees the layer";
  EXPECT_LE(max_abs_diff_rgb(r.frame(), ref), kMaxLevels);
}

// Property: the same on random rotated grids, with and without supersampling
// (with lens counts that fit the panel it finds the footprint defect above,
// which RotatedRendererProperty in registration_test.cpp did not).
RC_GTEST_PROP(CpuRendererProperty, RotatedGridAgreesWithReferenceOnRandomScenes, ()) {
  Scene s;
  s.display.panel_w_px = *rc::gen::inRange(8, 97);
  s.display.panel_h_px = *rc::gen::inRange(8, 81);
  s.display.pixel_pitch_mm = *rc::gen::inRange(100, 300) / 1000.0;
  const double px = *rc::gen::inRange(2500, 14000) / 1000.0;
  s.display.lens_pitch_px = std::array<double, 2>{px * (1.0 + *rc::gen::inRange(-10000, 10001) / 1e6),
                                                  px * (1.0 + *rc::gen::inRange(-10000, 10001) / 1e6)};
  s.display.lens_pitch_mm = px * s.display.pixel_pitch_mm;
  s.display.rotation_deg = *rc::gen::inRange(-2000000, 2000001) / 1e6;
  s.display.lens_nx = std::max(1, int(s.display.panel_w_px / px) + *rc::gen::inRange(-3, 4));
  s.display.lens_ny = std::max(1, int(s.display.panel_h_px / px) + *rc::gen::inRange(-3, 4));
  s.display.panel_offset_x_mm = *rc::gen::inRange(-500, 501) / 1000.0 * s.display.lens_pitch_mm;
  const int w = *rc::gen::inRange(1, 40), h = *rc::gen::inRange(1, 40);
  s.layers.push_back(make_layer("l", textured_image(w, h, 5), *rc::gen::inRange(-30000, 30000) / 1000.0,
                                *rc::gen::inRange(3000, 40000) / 1000.0, *rc::gen::inRange(3000, 30000) / 1000.0,
                                *rc::gen::inRange(-8000, 8000) / 1000.0, *rc::gen::inRange(-6000, 6000) / 1000.0));
  Effects e;
  e.supersample = *rc::gen::inRange(1, 4);
  RC_PRE(validate(s).empty() && s.display.rotation_deg != 0.0);
  CpuRenderer r(s, e);
  r.render();
  RC_ASSERT(max_abs_diff_rgb(r.frame(), render_reference(s, e)) <= kMaxLevels);
}

}  // namespace
}  // namespace lippmann::render
