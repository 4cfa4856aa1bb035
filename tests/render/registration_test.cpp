// The lens sheet's registration (rotation_deg, lens_pitch_px, panel offset;
// docs/registration.md): the display model's rotated grid, the CPU renderer's
// rotated path against the reference, and the hard cases.

#include "render/registration.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>

#include "plane_match.h"
#include "render/cpu_renderer.h"
#include "render/effects.h"
#include "render/optics.h"
#include "render/reconstruct.h"
#include "render/reference_renderer.h"
#include "test_helpers.h"

namespace lippmann::render {
namespace {

using test::make_layer;
using test::textured_image;

constexpr int kMaxLevels = 1;  // float fast path against the double reference

// The seed's geometry on a smaller panel (fast enough for many cases), with
// a boat in front and a beach behind.
Scene small_scene() {
  Scene s;
  s.display.panel_w_px = 160;
  s.display.panel_h_px = 120;
  s.display.lens_nx = 26;
  s.display.lens_ny = 20;
  auto boat = std::make_shared<ImageRGBA8>(*textured_image(40, 28, 5));
  for (int r = 0; r < boat->height; ++r)
    for (int c = 0; c < boat->width; ++c)
      if (r < 4 || c < 3) boat->at(c, r)[3] = std::uint8_t(c < 2 ? 0 : 128);
  s.layers.push_back(make_layer("boat", boat, 18.0, 12.0, 8.4, 1.0, -0.5));
  s.layers.push_back(make_layer("beach", textured_image(60, 44, 9), -15.0, 30.0, 22.0));
  return s;
}

Effects all_effects(int supersample = 1) {
  Effects e;
  e.occlusion = true;
  e.alpha = true;
  e.supersample = supersample;
  return e;
}

void expect_finite_opaque(const ImageRGBA8& im) {
  for (std::size_t i = 3; i < im.pixels.size(); i += 4) ASSERT_EQ(im.pixels[i], 255);
}

TEST(LensGrid, AtRotationZeroEqualsTheAxisAlignedFunctions) {
  DisplayParams d;
  d.viewer_distance_mm = 450.0;
  for (bool vd : {false, true}) {
    const LensGrid g(d, vd);
    EXPECT_EQ(g.cos_theta(), 1.0);
    EXPECT_EQ(g.sin_theta(), 0.0);
    for (int k = 0; k < 2000; ++k) {
      const double x = -90.0 + 0.0917 * k, y = 70.0 - 0.0713 * k;
      const LensCell c = g.cell(x, y);
      const int i = lens_index_x(d, x, vd), j = lens_index_y(d, y, vd);
      EXPECT_EQ(c.i, i >= 0 && j >= 0 ? i : -1);
      EXPECT_EQ(c.j, i >= 0 && j >= 0 ? j : -1);
    }
    for (int i = 0; i < d.lens_nx; i += 7)
      for (int j = 0; j < d.lens_ny; j += 11) {
        EXPECT_EQ(g.center(i, j).x, lens_center_x_mm(d, i));
        EXPECT_EQ(g.center(i, j).y, lens_center_y_mm(d, j));
      }
  }
}

TEST(LensGrid, ARotatedLensCentreLiesInItsOwnCell) {
  for (double deg : {0.1, -0.7, 2.0, 30.0, 45.0, -45.0, 1e-9}) {
    DisplayParams d;
    d.rotation_deg = deg;
    d.lens_pitch_px = std::array<double, 2>{6.81, 6.79};
    const LensGrid g(d, false);
    for (int i = 0; i < d.lens_nx; i += 13)
      for (int j = 0; j < d.lens_ny; j += 17) {
        const PointMm c = g.center(i, j);
        EXPECT_EQ(g.cell(c.x, c.y), (LensCell{i, j})) << deg << " deg, lens " << i << "," << j;
      }
    // The rotation is counter-clockwise as the viewer sees it (y up): the
    // rightmost lens's centre moves up for a positive angle.
    const PointMm right = g.center(d.lens_nx - 1, d.lens_ny / 2);
    const double flat_y = lens_center_y_mm(d, d.lens_ny / 2);
    if (deg > 0) {
      EXPECT_GT(right.y, flat_y);
    }
    if (deg < 0) {
      EXPECT_LT(right.y, flat_y);
    }
  }
}

TEST(LensGrid, MeasuredPitchReplacesTheNominalRatio) {
  DisplayParams d;
  d.lens_pitch_px = std::array<double, 2>{7.0, 6.5};
  EXPECT_DOUBLE_EQ(lens_pitch_x_mm(d), 7.0 * d.pixel_pitch_mm);
  EXPECT_DOUBLE_EQ(lens_pitch_y_mm(d), 6.5 * d.pixel_pitch_mm);
  EXPECT_DOUBLE_EQ(lens_center_x_mm(d, 0), (0.5 - 75.0) * 7.0 * d.pixel_pitch_mm);
  EXPECT_DOUBLE_EQ(lens_center_y_mm(d, 0), (75.0 - 0.5) * 6.5 * d.pixel_pitch_mm);
  EXPECT_FALSE(is_rotated(d));  // a pitch alone keeps the separable path
  EXPECT_EQ(make_ray_geometry(d, 1, false).rotated, nullptr);
  d.rotation_deg = 1e-9;
  EXPECT_NE(make_ray_geometry(d, 1, false).rotated, nullptr);
}

TEST(Registration, ValidationNamesKeyAndValue) {
  DisplayParams d;
  d.rotation_deg = std::numeric_limits<double>::quiet_NaN();
  d.lens_pitch_px = std::array<double, 2>{0.0, std::numeric_limits<double>::infinity()};
  std::vector<ParamIssue> issues = validate(d);
  ASSERT_EQ(issues.size(), 3u);
  EXPECT_EQ(to_string(issues[0]), "display.rotation_deg = nan: must be a finite number");
  EXPECT_EQ(issues[1].key, "display.lens_pitch_px[0]");
  EXPECT_EQ(issues[1].value, "0");
  EXPECT_EQ(issues[2].key, "display.lens_pitch_px[1]");
  d.lens_pitch_px.reset();
  d.rotation_deg = 45.5;
  issues = validate(d);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].value, "45.5");
  d.rotation_deg = -45.0;
  EXPECT_TRUE(validate(d).empty());
}

TEST(PanelGridOverlap, IsTheSharedAreaOverTheSmallerOneAndRefusesAGridBesideThePanel) {
  const DisplayParams seed;  // grid 162 x 162 mm, panel 162.56 x 121.92 mm
  const double pw = seed.panel_w_px * seed.pixel_pitch_mm, ph = seed.panel_h_px * seed.pixel_pitch_mm;
  const double grid = seed.lens_nx * seed.lens_pitch_mm;
  EXPECT_NEAR(panel_grid_overlap(seed), grid * ph / (pw * ph), 1e-12);
  // Moved right by half the panel: the panel's left half meets the grid's right half.
  DisplayParams d = seed;
  d.panel_offset_x_mm = pw / 2;
  EXPECT_NEAR(panel_grid_overlap(d), (grid / 2) * ph / (pw * ph), 1e-12);
  d.panel_offset_x_mm = -pw / 2;  // the mirror image
  EXPECT_NEAR(panel_grid_overlap(d), (grid / 2) * ph / (pw * ph), 1e-12);
  // A small grid turned 45 degrees inside the panel: all of it (the smaller).
  d = seed;
  d.lens_nx = d.lens_ny = 40;
  d.rotation_deg = 45;
  EXPECT_NEAR(panel_grid_overlap(d), 1.0, 1e-12);
  // Its diamond's tip just past the panel's right edge: a triangle is cut off.
  const double half_diag = 40 * seed.lens_pitch_mm / std::sqrt(2.0);
  d.panel_offset_x_mm = -(pw / 2 - half_diag) - 5;
  const double side = 40 * seed.lens_pitch_mm;
  EXPECT_NEAR(panel_grid_overlap(d), 1 - 5.0 * 5.0 / (side * side), 1e-9);
  // Beside the panel, far away, or degenerate: 0, never NaN.
  d = seed;
  d.panel_offset_x_mm = 10000;
  d.panel_offset_y_mm = -10000;
  EXPECT_EQ(panel_grid_overlap(d), 0.0);
  d.panel_offset_x_mm = pw / 2 + grid / 2;  // edge to edge
  d.panel_offset_y_mm = 0;
  EXPECT_EQ(panel_grid_overlap(d), 0.0);
  // The check: at the edge of kMinPanelGridOverlap, named and with the figure.
  Registration r;
  r.offset_x_mm = 10000;
  r.offset_y_mm = -10000;
  const auto issues = validate_registration(r, seed);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].key, "registration.panel_offset_mm");
  EXPECT_EQ(issues[0].value, "[10000, -10000]");
  EXPECT_NE(issues[0].message.find("covers 0 % of the panel"), std::string::npos) << issues[0].message;
  r.offset_y_mm = 0;
  r.offset_x_mm = 0.3 * pw;  // about 0.7 of the panel still covered
  EXPECT_TRUE(validate_registration(r, seed).empty());
  r.offset_x_mm = 0.75 * pw;  // the grid's right edge leaves less than half
  EXPECT_EQ(validate_registration(r, seed).size(), 1U);
}

RC_GTEST_PROP(PanelGridOverlapProperty, IsAFractionForEveryFiniteRegistration, ()) {
  DisplayParams d;
  d.rotation_deg = *rc::gen::inRange(-450, 451) / 10.0;
  d.panel_offset_x_mm = *rc::gen::inRange(-300000, 300001) / 1000.0;
  d.panel_offset_y_mm = *rc::gen::inRange(-300000, 300001) / 1000.0;
  d.lens_nx = *rc::gen::inRange(1, 400);
  d.lens_ny = *rc::gen::inRange(1, 400);
  const double f = panel_grid_overlap(d);
  RC_ASSERT(std::isfinite(f));
  RC_ASSERT(f >= 0.0);
  RC_ASSERT(f <= 1.0);
  // Rotating by 180 degrees about the centre and mirroring the offset is the same picture.
  DisplayParams m = d;
  m.panel_offset_x_mm = -d.panel_offset_x_mm;
  m.panel_offset_y_mm = -d.panel_offset_y_mm;
  RC_ASSERT(std::abs(panel_grid_overlap(m) - f) <= 1e-9);
}

TEST(RotatedRenderer, MatchesReferenceOnTheSeedDisplay) {
  Scene s;
  s.display.rotation_deg = 0.3;
  s.display.lens_pitch_px = std::array<double, 2>{6.8157, 6.8001};
  s.layers = small_scene().layers;
  s.layers[0].width_mm = 36.0;
  s.layers[0].height_mm = 25.2;
  s.layers[1].width_mm = 172.0;
  s.layers[1].height_mm = 132.0;
  CpuRenderer r(s, all_effects());
  ASSERT_NE(r.geometry().rotated, nullptr);
  r.render();
  EXPECT_LE(max_abs_diff_rgb(r.frame(), render_reference(s, all_effects())), kMaxLevels);
}

TEST(RotatedRenderer, ARotationMovesTheElementalImages) {
  // Not a no-op: 0.5 degree on the small panel changes many pixels.
  Scene s = small_scene();
  CpuRenderer flat(s, all_effects());
  flat.render();
  s.display.rotation_deg = 0.5;
  CpuRenderer turned(s, all_effects());
  turned.render();
  long long changed = 0;
  for (std::size_t i = 0; i < flat.frame().pixels.size(); ++i)
    changed += flat.frame().pixels[i] != turned.frame().pixels[i];
  EXPECT_GT(changed, 1000);
}

TEST(RotatedRenderer, TinyRotationMatchesTheUnrotatedFrame) {
  // 1e-9 degree takes the rotated path; its rays differ from the unrotated
  // ones by ~1e-9 mm, far below one level.
  Scene s = small_scene();
  CpuRenderer flat(s, all_effects());
  flat.render();
  s.display.rotation_deg = 1e-9;
  CpuRenderer tiny(s, all_effects());
  ASSERT_NE(tiny.geometry().rotated, nullptr);
  tiny.render();
  EXPECT_LE(max_abs_diff_rgb(tiny.frame(), flat.frame()), kMaxLevels);
}

TEST(RotatedRenderer, SupersamplingAndViewerDistanceMatchReference) {
  Scene s = small_scene();
  s.display.rotation_deg = -1.3;
  s.display.viewer_distance_mm = 420.0;
  for (int n : {1, 2, 3}) {
    Effects e = all_effects(n);
    e.viewer_distance = true;
    CpuRenderer r(s, e);
    r.render();
    EXPECT_LE(max_abs_diff_rgb(r.frame(), render_reference(s, e)), kMaxLevels) << "N = " << n;
  }
}

TEST(RotatedRenderer, AMoveEqualsAFullRender) {
  Scene s = small_scene();
  s.display.rotation_deg = 1.7;
  CpuRenderer r(s, all_effects(2));
  r.render();
  for (const auto& [x, y, z] : {std::tuple{3.0, 2.0, 25.0}, std::tuple{-6.0, 0.0, 0.0}, std::tuple{0.5, -4.0, -20.0}}) {
    const MoveResult m = r.move_layer(0, x, y, z);
    ASSERT_TRUE(m.ok) << m.error;
    EXPECT_LT(m.pixels_recomputed, 2LL * 160 * 120);
    Scene moved = s;
    moved.layers[0].center_x_mm = x;
    moved.layers[0].center_y_mm = y;
    moved.layers[0].depth_mm = z;
    CpuRenderer full(moved, all_effects(2));
    full.render();
    EXPECT_EQ(r.frame().pixels, full.frame().pixels) << "move to " << x << "," << y << "," << z;
  }
}

struct RegistrationCase {
  const char* name;
  void (*setup)(Scene&);
};

const RegistrationCase kHardCases[] = {{"rotation_exactly_0", [](Scene& s) { s.display.rotation_deg = 0.0; }},
                                       {"rotation_45", [](Scene& s) { s.display.rotation_deg = 45.0; }},
                                       {"rotation_minus_45", [](Scene& s) { s.display.rotation_deg = -45.0; }},
                                       {"rotation_1em9", [](Scene& s) { s.display.rotation_deg = 1e-9; }},
                                       {"rotation_minus_1em9", [](Scene& s) { s.display.rotation_deg = -1e-9; }},
                                       {"integer_pitch_px",
                                        [](Scene& s) {
                                          s.display.lens_pitch_px = std::array<double, 2>{7.0, 7.0};
                                          s.display.rotation_deg = 0.25;
                                        }},
                                       {"integer_pitch_px_unrotated",
                                        [](Scene& s) {
                                          s.display.lens_pitch_px = std::array<double, 2>{7.0, 7.0};
                                        }},
                                       {"lens_centres_on_pixel_boundaries",
                                        [](Scene& s) {
                                          // 4 px lenses, an even lens count and a panel offset of half a pixel:
                                          // every lens centre and every cell edge lies on a pixel boundary (the
                                          // rotation of 1e-9 degree puts this on the rotated path).
                                          s.display.lens_pitch_px = std::array<double, 2>{4.0, 4.0};
                                          s.display.lens_nx = 40;
                                          s.display.lens_ny = 30;
                                          s.display.panel_offset_x_mm = 0.5 * s.display.pixel_pitch_mm;
                                          s.display.panel_offset_y_mm = 0.5 * s.display.pixel_pitch_mm;
                                          s.display.rotation_deg = 1e-9;
                                        }},
                                       {"pixel_centres_on_cell_boundaries",
                                        [](Scene& s) {
                                          s.display.lens_pitch_px = std::array<double, 2>{4.0, 4.0};
                                          s.display.lens_nx = 40;
                                          s.display.lens_ny = 30;
                                          s.display.rotation_deg = 1e-12;
                                        }},
                                       {"layer_on_lens_plane",
                                        [](Scene& s) {
                                          s.display.rotation_deg = 0.8;
                                          s.layers[0].depth_mm = 0.0;
                                        }},
                                       {"layer_far_away",
                                        [](Scene& s) {
                                          s.display.rotation_deg = -0.8;
                                          s.layers[1].depth_mm = -9000.0;
                                        }},
                                       {"rotated_grid_larger_than_panel",
                                        [](Scene& s) {
                                          s.display.rotation_deg = 20.0;
                                          s.display.lens_nx = 40;
                                          s.display.lens_ny = 40;
                                        }},
                                       {"one_lens",
                                        [](Scene& s) {
                                          s.display.rotation_deg = 10.0;
                                          s.display.lens_nx = s.display.lens_ny = 1;
                                        }},
                                       {"rpii", [](Scene& s) {
                                          s.display.rotation_deg = 0.4;
                                          s.display.gap_mm = 3.3;
                                        }}};

class RegistrationHardCases : public ::testing::TestWithParam<RegistrationCase> {};

TEST_P(RegistrationHardCases, FiniteAndEqualToReference) {
  Scene s = small_scene();
  GetParam().setup(s);
  ASSERT_TRUE(validate(s).empty()) << to_string(validate(s).front());
  for (int n : {1, 2}) {
    const Effects e = all_effects(n);
    CpuRenderer r(s, e);
    r.render();
    expect_finite_opaque(r.frame());
    EXPECT_LE(max_abs_diff_rgb(r.frame(), render_reference(s, e)), kMaxLevels) << "N = " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(All, RegistrationHardCases, ::testing::ValuesIn(kHardCases),
                         [](const ::testing::TestParamInfo<RegistrationCase>& p) { return std::string(p.param.name); });

// Property: random registrations (rotation within +-2 degrees, pitch within
// +-1 %, offsets within a lens) on random small displays and scenes: the
// fast renderer agrees with the reference, and a move equals a full render.
RC_GTEST_PROP(RotatedRendererProperty, AgreesWithReferenceOnRandomRegistrations, ()) {
  Scene s;
  DisplayParams& d = s.display;
  d.panel_w_px = *rc::gen::inRange(1, 97);
  d.panel_h_px = *rc::gen::inRange(1, 81);
  d.pixel_pitch_mm = *rc::gen::inRange(50, 400) / 1000.0;
  d.lens_pitch_mm = *rc::gen::inRange(300, 3000) / 1000.0;
  d.gap_mm = *rc::gen::inRange(500, 6000) / 1000.0;
  d.focal_mm = d.gap_mm;
  d.rotation_deg = *rc::gen::inRange(-200000, 200001) / 100000.0;
  // Mostly an array that about covers the panel (its edges and the layers'
  // footprints then lie inside it, where a footprint error shows), sometimes
  // any size.
  const double per_lens = d.lens_pitch_mm / d.pixel_pitch_mm;
  if (*rc::gen::inRange(0, 4) > 0) {
    d.lens_nx = std::max(1, int(d.panel_w_px / per_lens) + *rc::gen::inRange(-3, 4));
    d.lens_ny = std::max(1, int(d.panel_h_px / per_lens) + *rc::gen::inRange(-3, 4));
  } else {
    d.lens_nx = *rc::gen::inRange(1, 40);
    d.lens_ny = *rc::gen::inRange(1, 40);
  }
  if (*rc::gen::arbitrary<bool>()) {
    const double nominal = d.lens_pitch_mm / d.pixel_pitch_mm;
    d.lens_pitch_px = std::array<double, 2>{nominal * (1.0 + *rc::gen::inRange(-1000, 1001) / 100000.0),
                                            nominal * (1.0 + *rc::gen::inRange(-1000, 1001) / 100000.0)};
  }
  d.panel_offset_x_mm = d.lens_pitch_mm * *rc::gen::inRange(-1000, 1001) / 1000.0;
  d.panel_offset_y_mm = d.lens_pitch_mm * *rc::gen::inRange(-1000, 1001) / 1000.0;
  if (*rc::gen::arbitrary<bool>()) d.viewer_distance_mm = *rc::gen::inRange(100, 2000) * 1.0;
  const int n_layers = *rc::gen::inRange(1, 4);
  for (int k = 0; k < n_layers; ++k) {
    const int w = *rc::gen::inRange(1, 40), h = *rc::gen::inRange(1, 40);
    auto img = std::make_shared<ImageRGBA8>(*textured_image(w, h, unsigned(k + 11)));
    if (*rc::gen::arbitrary<bool>())
      for (std::size_t i = 3; i < img->pixels.size(); i += 8) img->pixels[i] = std::uint8_t(i % 256);
    s.layers.push_back(make_layer(std::string("l").append(std::to_string(k)), img,
                                  *rc::gen::inRange(-30000, 30000) / 1000.0, *rc::gen::inRange(1000, 30000) / 1000.0,
                                  *rc::gen::inRange(1000, 30000) / 1000.0, *rc::gen::inRange(-5000, 5000) / 1000.0,
                                  *rc::gen::inRange(-5000, 5000) / 1000.0));
  }
  Effects e;
  e.occlusion = *rc::gen::arbitrary<bool>();
  e.alpha = *rc::gen::arbitrary<bool>();
  e.viewer_distance = d.viewer_distance_mm.has_value() && *rc::gen::arbitrary<bool>();
  e.supersample = *rc::gen::inRange(1, 4);
  RC_PRE(validate(s).empty());
  CpuRenderer r(s, e);
  r.render();
  RC_ASSERT(max_abs_diff_rgb(r.frame(), render_reference(s, e)) <= kMaxLevels);

  const double x = *rc::gen::inRange(-8000, 8000) / 1000.0;
  const double z = *rc::gen::inRange(-30000, 30000) / 1000.0;
  RC_ASSERT(test::move_equals_full_render(r, s, e, 0, x, 0.5, z));
}

TEST(RotatedEffects, OverlapIsFoundThroughTheRotatedGrid) {
  Scene s = small_scene();
  s.display.rotation_deg = 1.0;
  bool occlusion = false;
  for (const EffectNote& n : needed_effects(s)) occlusion |= n.effect == "occlusion";
  EXPECT_TRUE(occlusion);
  // Two small layers far apart sideways never meet on a ray.
  s.layers[0].width_mm = s.layers[0].height_mm = 1.0;
  s.layers[0].center_x_mm = -10.0;
  s.layers[0].depth_mm = 1.0;
  s.layers[1].width_mm = s.layers[1].height_mm = 1.0;
  s.layers[1].center_x_mm = 10.0;
  s.layers[1].depth_mm = -1.0;
  occlusion = false;
  for (const EffectNote& n : needed_effects(s)) occlusion |= n.effect == "occlusion";
  EXPECT_FALSE(occlusion);
}

TEST(FringePeriod, FollowsTheGratingFormulaAndNeverGivesNaN) {
  const double p = 1.08;
  EXPECT_NEAR(*fringe_period_mm(p, 0.1, 0.0), p / (0.1 * M_PI / 180.0), 0.01);  // 618.8 mm
  EXPECT_NEAR(*fringe_period_mm(p, 2.0, 0.0), 30.95, 0.01);
  EXPECT_NEAR(*fringe_period_mm(p, 0.0, 0.002), p * 1.002 / 0.002, 1e-9);
  EXPECT_NEAR(*fringe_period_mm(p, 0.0, -0.01), p * 0.99 / 0.01, 1e-9);
  // Both errors: shorter than either alone.
  EXPECT_LT(*fringe_period_mm(p, 0.1, 0.002), *fringe_period_mm(p, 0.0, 0.002));
  EXPECT_LT(*fringe_period_mm(p, 0.1, 0.002), *fringe_period_mm(p, 0.1, 0.0));
  // No error: no fringe. A tiny one: a finite, huge period.
  EXPECT_FALSE(fringe_period_mm(p, 0.0, 0.0).has_value());
  const auto tiny = fringe_period_mm(p, 1e-9, 0.0);
  ASSERT_TRUE(tiny.has_value());
  EXPECT_TRUE(std::isfinite(*tiny));
  EXPECT_GT(*tiny, 1e10);
  EXPECT_FALSE(fringe_period_mm(p, std::nan(""), 0.0).has_value());
  EXPECT_FALSE(fringe_period_mm(p, 0.0, -1.0).has_value());
  EXPECT_FALSE(fringe_period_mm(0.0, 0.1, 0.0).has_value());
  EXPECT_FALSE(fringe_period_mm(p, 1e-300, 0.0).has_value());  // the period overflows: no number to give
}

TEST(RegistrationReportTest, SaysWhatTheSheetIsAndWhatAnErrorDoes) {
  DisplayParams d;
  RegistrationReport r = registration_report(d);
  EXPECT_FALSE(r.pitch_measured);
  EXPECT_DOUBLE_EQ(r.pitch_px_x, r.nominal_pitch_px);
  EXPECT_NEAR(r.corner_shift_px_per_0p1deg, 0.5 * std::hypot(162.0, 162.0) * 0.1 * M_PI / 180.0 / 0.15875, 1e-9);
  EXPECT_NEAR(r.fringe_mm_per_0p1deg, 618.8, 0.1);
  d.rotation_deg = 0.25;
  d.lens_pitch_px = std::array<double, 2>{6.81, 6.79};
  r = registration_report(d);
  EXPECT_TRUE(r.pitch_measured);
  EXPECT_DOUBLE_EQ(r.rotation_deg, 0.25);
  EXPECT_NEAR(r.pitch_px_y, 6.79, 1e-12);
}

// Reconstruction through the sheet as it sits (docs/registration.md): the
// seed's optics on a 320 x 240 panel, a textured layer at 12 mm (inside the
// sharp range), 3 texels a mm.
struct Seen {
  test::PlaneMatch best;
};
Seen seen_through(const DisplayParams& rendered_for, const DisplayParams& truth) {
  constexpr double kZ = 12.0, kW = 40.0, kH = 30.0;
  const auto texture = textured_image(int(kW * 3), int(kH * 3), 5);
  Scene s;
  s.display = rendered_for;
  s.layers.push_back(make_layer("tex", texture, kZ, kW, kH));
  CpuRenderer r(s, Effects{});
  r.render();
  return {test::best_plane(r.frame(), truth, *texture, test::layer_grid(kW, kH, 3), kZ)};
}

DisplayParams small_optics(double rotation_deg, double pitch_rel) {
  DisplayParams d;
  d.panel_w_px = 320;
  d.panel_h_px = 240;
  d.lens_nx = 48;
  d.lens_ny = 36;
  d.rotation_deg = rotation_deg;
  const double nominal = d.lens_pitch_mm / d.pixel_pitch_mm;
  if (pitch_rel != 0.0) d.lens_pitch_px = std::array<double, 2>{nominal * (1 + pitch_rel), nominal * (1 + pitch_rel)};
  return d;
}

TEST(RegistrationOptics, RenderedForTheTrueRegistrationALayerIsSeenAtItsDepth) {
  for (const auto& [rot, pitch] :
       {std::pair{0.0, 0.0}, std::pair{0.1, 0.0}, std::pair{0.3, 0.002}, std::pair{-1.5, -0.005}}) {
    const DisplayParams d = small_optics(rot, pitch);
    const Seen s = seen_through(d, d);
    EXPECT_NEAR(s.best.depth_mm, 12.0, 0.25) << rot << " deg, pitch " << pitch;
    EXPECT_GT(s.best.psnr_db, 23.5) << rot << " deg, pitch " << pitch;
  }
}

TEST(RegistrationOptics, AnErrorOfATenthOfADegreeIsMeasuredAndCorrectingItRestoresTheImage) {
  const Seen corrected = seen_through(small_optics(0.1, 0), small_optics(0.1, 0));
  const Seen off_01 = seen_through(small_optics(0, 0), small_optics(0.1, 0));
  const Seen off_05 = seen_through(small_optics(0, 0), small_optics(0.5, 0));
  const Seen pitch_02 = seen_through(small_optics(0, 0), small_optics(0, 0.002));
  // Measured (docs/bench/registration.md): 24.3 dB corrected, 21.0 at 0.1
  // degree off, 14.3 at 0.5, 20.1 with the pitch 0.2 % off.
  EXPECT_GT(corrected.best.psnr_db, off_01.best.psnr_db + 1.5);
  EXPECT_GT(off_01.best.psnr_db, off_05.best.psnr_db + 3.0);
  EXPECT_GT(corrected.best.psnr_db, pitch_02.best.psnr_db + 1.5);
}

}  // namespace
}  // namespace lippmann::render
