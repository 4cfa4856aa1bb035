#include "render/display.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "render/optics.h"

namespace lippmann::render {
namespace {

TEST(Display, SeedPanelFigures) {
  const DisplayParams d;
  EXPECT_NEAR(viewing_angle_rad(d) * 180.0 / M_PI, 20.41, 0.005);  // eq. 1, docs/geometry.md
  EXPECT_NEAR(pixels_per_lens(d, false), 1.08 / 0.15875, 1e-12);
  EXPECT_NE(pixels_per_lens(d, false), std::round(pixels_per_lens(d, false)));
  EXPECT_EQ(integral_mode(d), IntegralMode::DPII);
  EXPECT_EQ(inverse_central_depth_per_mm(d), 0.0);
  EXPECT_TRUE(validate(d).empty());
}

TEST(Display, PixelAndLensCentresFollowGeometryNotes) {
  DisplayParams d;
  d.panel_w_px = 4;
  d.panel_h_px = 2;
  d.pixel_pitch_mm = 1.0;
  d.lens_nx = 2;
  d.lens_ny = 2;
  d.lens_pitch_mm = 2.0;
  EXPECT_DOUBLE_EQ(pixel_center_x_mm(d, 0), -1.5);
  EXPECT_DOUBLE_EQ(pixel_center_x_mm(d, 3), 1.5);
  EXPECT_DOUBLE_EQ(pixel_center_y_mm(d, 0), 0.5);  // row 0 is the top
  EXPECT_DOUBLE_EQ(pixel_center_y_mm(d, 1), -0.5);
  EXPECT_DOUBLE_EQ(lens_center_x_mm(d, 0), -1.0);
  EXPECT_DOUBLE_EQ(lens_center_y_mm(d, 0), 1.0);
  d.panel_offset_x_mm = 0.25;
  EXPECT_DOUBLE_EQ(pixel_center_x_mm(d, 0), -1.25);
}

TEST(Display, PointOnALensBoundaryBelongsToTheLensRightOrBelow) {
  DisplayParams d;
  d.lens_nx = 4;
  d.lens_ny = 4;
  d.lens_pitch_mm = 1.0;  // boundaries at -2, -1, 0, 1, 2: exactly representable
  EXPECT_EQ(lens_index_x(d, 0.0, false), 2);
  EXPECT_EQ(lens_index_x(d, -1.0, false), 1);
  EXPECT_EQ(lens_index_x(d, -2.0, false), 0);
  EXPECT_EQ(lens_index_x(d, 2.0, false), -1);  // right edge of the array: outside
  EXPECT_EQ(lens_index_x(d, -2.0000001, false), -1);
  EXPECT_EQ(lens_index_y(d, 0.0, false), 2);  // y up, rows down: the lens below
  EXPECT_EQ(lens_index_y(d, 2.0, false), 0);
  EXPECT_EQ(lens_index_y(d, -2.0, false), -1);
  EXPECT_EQ(lens_index_x(d, std::numeric_limits<double>::quiet_NaN(), false), -1);
  EXPECT_EQ(lens_index_x(d, std::numeric_limits<double>::infinity(), false), -1);
}

TEST(Display, FiniteViewerWidensTheElementalPitch) {
  DisplayParams d;
  d.viewer_distance_mm = 500.0;
  EXPECT_NEAR(elemental_pitch_mm(d, true), 1.08 * 503.0 / 500.0, 1e-12);
  EXPECT_DOUBLE_EQ(elemental_pitch_mm(d, false), 1.08);
  // The cell of the outermost lens is centred on the projection of its lens
  // centre from the viewer: x_L (D + g) / D.
  const double xl = lens_center_x_mm(d, 149);
  EXPECT_EQ(lens_index_x(d, xl * 503.0 / 500.0, true), 149);
  EXPECT_EQ(lens_index_x(d, xl * 503.0 / 500.0 + 0.54 * 503.0 / 500.0 - 1e-9, true), 149);
}

TEST(Display, ValidationNamesKeyAndValue) {
  DisplayParams d;
  d.gap_mm = -3.0;
  d.pixel_pitch_mm = std::numeric_limits<double>::quiet_NaN();
  d.lens_nx = 0;
  const auto issues = validate(d);
  ASSERT_EQ(issues.size(), 3u);
  bool gap = false, nan = false, count = false;
  for (const auto& i : issues) {
    gap |= i.key == "display.gap_mm" && i.value == "-3";
    nan |= i.key == "display.pixel_pitch_mm" && i.value == "nan";
    count |= i.key == "display.lens_count[0]" && i.value == "0";
  }
  EXPECT_TRUE(gap && nan && count);
}

TEST(Optics, DpiiSharpRangeIsGapTimesPixelsPerLens) {
  const DisplayParams d;
  const OpticsReport r = optics_report(d, false);
  ASSERT_TRUE(r.has_sharp_range);
  const double expect = d.gap_mm * d.lens_pitch_mm / d.pixel_pitch_mm;  // docs/optics.md
  EXPECT_NEAR(r.sharp_max_mm, expect, 1e-6);
  EXPECT_NEAR(r.sharp_min_mm, -expect, 1e-6);
  EXPECT_NEAR(spot_size_mm(d, 0.0), d.lens_pitch_mm, 1e-12);
  EXPECT_NEAR(spot_size_mm(d, r.sharp_max_mm), 2 * d.lens_pitch_mm, 1e-6);
  EXPECT_FALSE(r.central_depth_mm.has_value());
}

TEST(Optics, RpiiHasACentralDepthAndARangeAroundIt) {
  DisplayParams d;
  d.gap_mm = 3.6;  // g > f: real image plane at d = f g / (g - f) = 18 mm
  const OpticsReport r = optics_report(d, false);
  EXPECT_EQ(r.mode, IntegralMode::RPII);
  ASSERT_TRUE(r.central_depth_mm.has_value());
  EXPECT_NEAR(*r.central_depth_mm, 3.0 * 3.6 / 0.6, 1e-9);
  ASSERT_TRUE(r.has_sharp_range);
  EXPECT_LT(r.sharp_min_mm, *r.central_depth_mm);
  EXPECT_GT(r.sharp_max_mm, *r.central_depth_mm);
  // The spot is smallest at the central depth: the pixel is imaged there.
  EXPECT_LT(spot_size_mm(d, *r.central_depth_mm), spot_size_mm(d, 0.0));
  for (double z : {r.sharp_min_mm, r.sharp_max_mm}) EXPECT_NEAR(spot_size_mm(d, z), 2 * d.lens_pitch_mm, 1e-6);

  // g = 3.3 images the pixel at 33 mm but magnified 10x, larger than the
  // lens: the smallest spot is then at the lens plane, and the range is
  // still one finite interval.
  d.gap_mm = 3.3;
  const OpticsReport w = optics_report(d, false);
  ASSERT_TRUE(w.has_sharp_range);
  EXPECT_LT(w.sharp_min_mm, 0.0);
  EXPECT_GT(w.sharp_max_mm, 0.0);

  d.gap_mm = 2.7;  // g < f: virtual image plane, d < 0
  const OpticsReport v = optics_report(d, false);
  ASSERT_TRUE(v.central_depth_mm.has_value());
  EXPECT_LT(*v.central_depth_mm, 0.0);
  EXPECT_TRUE(std::isfinite(v.sharp_min_mm) && std::isfinite(v.sharp_max_mm));
}

TEST(Optics, ExtremeParametersStayFinite) {
  for (double pitch : {1e-3, 1e3}) {
    for (double pp : {1e-3, 10.0}) {
      DisplayParams d;
      d.lens_pitch_mm = pitch;
      d.pixel_pitch_mm = pp;
      for (double g : {1e-3, 3.0, 1e3}) {
        d.gap_mm = g;
        const OpticsReport r = optics_report(d, false);
        EXPECT_TRUE(std::isfinite(r.viewing_angle_deg));
        EXPECT_TRUE(std::isfinite(r.pixels_per_lens));
        EXPECT_TRUE(std::isfinite(r.sharp_min_mm) && std::isfinite(r.sharp_max_mm));
        EXPECT_LE(r.sharp_min_mm, r.sharp_max_mm);
      }
    }
  }
}

}  // namespace
}  // namespace lippmann::render
