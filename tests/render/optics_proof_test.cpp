// Tests that prove the optics: depth (orthoscopic, not mirrored), motion
// parallax of the right sign and size, and occlusion in every view, measured
// on rendered elemental image arrays through the reconstruction.

#include <gtest/gtest.h>

#include <cmath>

#include "render/cpu_renderer.h"
#include "render/reconstruct.h"
#include "test_helpers.h"

namespace lippmann::render {
namespace {

using test::make_layer;
using test::solid_image;
using test::textured_image;

// The seed's optics (pixel pitch, lens pitch, gap) on a smaller panel, so a
// depth scan stays fast; the lens count covers the panel.
DisplayParams small_seed_display() {
  DisplayParams d;
  d.panel_w_px = 320;
  d.panel_h_px = 240;
  d.lens_nx = 48;
  d.lens_ny = 36;
  return d;
}

ImageRGBA8 render_single(double z, const DisplayParams& d) {
  Scene s;
  s.display = d;
  s.layers.push_back(make_layer("tex", textured_image(120, 90, 5), z, 40.0, 30.0));
  CpuRenderer r(s, Effects{});
  r.render();
  return r.frame();
}

// Depth of least elemental-image disagreement: a coarse scan, then a fine one.
double best_depth(const ImageRGBA8& eia, const DisplayParams& d) {
  return depth_of_least_disagreement(eia, d, -30.0, 30.0, 1.0).value_or(0.0);
}

class DepthOfASingleLayer : public ::testing::TestWithParam<double> {};

TEST_P(DepthOfASingleLayer, IsFoundAtItsDepthNotTheMirroredOne) {
  const double z = GetParam();
  const DisplayParams d = small_seed_display();
  const ImageRGBA8 eia = render_single(z, d);
  const double found = best_depth(eia, d);
  EXPECT_NEAR(found, z, 0.4) << "layer at " << z << " mm located at " << found;
  // The measure separates a layer from its mirror image: a depth-reversed
  // (pseudoscopic) render of the same layer would be located at -z.
  const double at_true = *elemental_disagreement(eia, d, z);
  const double at_mirror = *elemental_disagreement(eia, d, -z);
  EXPECT_LT(at_true * 5.0, at_mirror);
  const ImageRGBA8 reversed = render_single(-z, d);
  EXPECT_NEAR(best_depth(reversed, d), -z, 0.4);
}

INSTANTIATE_TEST_SUITE_P(RealAndVirtualField, DepthOfASingleLayer, ::testing::Values(18.0, 12.0, 6.0, -6.0, -15.0));

TEST(Reconstruction, PlaneAtTheLayerDepthReproducesTheLayer) {
  const DisplayParams d = small_seed_display();
  const double z = 12.0;
  const ImageRGBA8 eia = render_single(z, d);
  // Grid with cells of 1/3 mm, the layer's own texel size (40 mm / 120 px),
  // aligned with its texels.
  PlaneGrid g;
  g.pitch_mm = 40.0 / 120.0;
  g.left_mm = -20.0;
  g.top_mm = 15.0;
  g.width = 120;
  g.height = 90;
  const auto truth = textured_image(120, 90, 5);
  const double at_z = psnr_rgb(reconstruct_plane(eia, d, z, g), *truth);
  const double at_mirror = psnr_rgb(reconstruct_plane(eia, d, -z, g), *truth);
  const double off = psnr_rgb(reconstruct_plane(eia, d, z + 4.0, g), *truth);
  EXPECT_GT(at_z, at_mirror + 3.0);
  EXPECT_GT(at_z, off + 3.0);
}

// Centroid (in lens columns/rows) of one colour channel of a view, weighted
// by that channel (the other layer has 0 in it, the background is black).
struct Centroid {
  double x = 0, y = 0, weight = 0;
};
Centroid centroid(const ImageRGBA8& view, int channel) {
  Centroid c;
  for (int r = 0; r < view.height; ++r)
    for (int col = 0; col < view.width; ++col) {
      const double w = view.at(col, r)[channel] / 255.0;
      c.x += w * (col + 0.5);
      c.y += w * (r + 0.5);
      c.weight += w;
    }
  if (c.weight > 0) c.x /= c.weight, c.y /= c.weight;
  return c;
}

TEST(MotionParallax, FrontAndBackLayersMoveOppositeByThePredictedAmount) {
  const double zf = 12.0, zb = -12.0;
  const double a = 6.0 * M_PI / 180.0;
  const DisplayParams d = small_seed_display();
  const double p = d.lens_pitch_mm;
  // A point (X, z) is seen by a far viewer in direction a through the lens at
  // X - z tan a (docs/optics.md), so between views -a and +a it moves by
  // -2 z tan(a) / p lenses.
  const double predicted_front = -2.0 * zf * std::tan(a) / p;
  const double predicted_back = -2.0 * zb * std::tan(a) / p;
  for (int axis = 0; axis < 2; ++axis) {
    // A view has one pixel per lens, so a centroid is quantised to the lens
    // grid; averaging over 32 sub-lens placements of the squares removes that.
    double front_shift = 0, back_shift = 0;
    const int placements = 32;
    for (int k = 0; k < placements; ++k) {
      const double off = p * k / placements;
      Scene s;
      s.display = d;
      s.layers.push_back(make_layer("front", solid_image(8, 8, 255, 0, 0), zf, 8.0, 8.0, -8.0 + off, off));
      s.layers.push_back(make_layer("back", solid_image(8, 8, 0, 0, 255), zb, 8.0, 8.0, 8.0 + off, off));
      CpuRenderer r(s, Effects{});
      r.render();
      const ImageRGBA8 left = reconstruct_view(r.frame(), d, axis == 0 ? -a : 0, axis == 1 ? -a : 0);
      const ImageRGBA8 right = reconstruct_view(r.frame(), d, axis == 0 ? a : 0, axis == 1 ? a : 0);
      const Centroid fl = centroid(left, 0), fr = centroid(right, 0);
      const Centroid bl = centroid(left, 2), br = centroid(right, 2);
      ASSERT_GT(fl.weight, 10.0);
      ASSERT_GT(bl.weight, 10.0);
      // View rows count downward while y points up: flip the sign on that axis.
      const double sign = axis == 0 ? 1.0 : -1.0;
      front_shift += sign * (axis == 0 ? fr.x - fl.x : fr.y - fl.y) / placements;
      back_shift += sign * (axis == 0 ? br.x - bl.x : br.y - bl.y) / placements;
    }
    EXPECT_NEAR(front_shift, predicted_front, 0.1) << "axis " << axis;
    EXPECT_NEAR(back_shift, predicted_back, 0.1) << "axis " << axis;
    EXPECT_LT(front_shift * back_shift, 0.0) << "front moves against back";
  }
}

TEST(Occlusion, FrontLayerHidesTheBackOneInEveryView) {
  Scene s;
  s.display = small_seed_display();
  const double zf = 10.0, zb = -10.0, half = 6.0;
  s.layers.push_back(make_layer("front", solid_image(8, 8, 255, 0, 0), zf, 2 * half, 2 * half));
  s.layers.push_back(make_layer("back", solid_image(8, 8, 0, 0, 255), zb, 100.0, 100.0));
  Effects e;
  e.occlusion = true;
  CpuRenderer r(s, e);
  r.render();
  const DisplayParams& d = s.display;
  int checked_front = 0, checked_back = 0, wrong = 0;
  for (double ax_deg : {-7.0, -3.5, 0.0, 3.5, 7.0}) {
    for (double ay_deg : {-7.0, 0.0, 7.0}) {
      const double tx = std::tan(ax_deg * M_PI / 180), ty = std::tan(ay_deg * M_PI / 180);
      const ImageRGBA8 v = reconstruct_view(r.frame(), d, std::atan(tx), std::atan(ty));
      for (int j = 1; j + 1 < d.lens_ny; ++j) {
        for (int i = 1; i + 1 < d.lens_nx; ++i) {
          // Where this lens's ray in this direction meets the front layer.
          const double x = lens_center_x_mm(d, i) + tx * zf, y = lens_center_y_mm(d, j) + ty * zf;
          const double margin = d.lens_pitch_mm;  // skip rays within a lens of the edge
          const std::uint8_t* px = v.at(i, j);
          if (std::abs(x) < half - margin && std::abs(y) < half - margin) {
            ++checked_front;
            wrong += !(px[0] > 200 && px[2] < 40);
          } else if (std::abs(x) > half + margin || std::abs(y) > half + margin) {
            ++checked_back;
            wrong += !(px[2] > 200 && px[0] < 40);
          }
        }
      }
    }
  }
  EXPECT_GT(checked_front, 15 * 20);
  EXPECT_GT(checked_back, 15 * 500);
  EXPECT_EQ(wrong, 0);
}

TEST(Reconstruction, HardInputsGiveStatusNotNaN) {
  const DisplayParams d = small_seed_display();
  const ImageRGBA8 eia = render_single(5.0, d);
  EXPECT_FALSE(elemental_disagreement(eia, d, 0.0).has_value());
  EXPECT_FALSE(elemental_disagreement(eia, d, std::nan("")).has_value());
  const auto tiny = elemental_disagreement(eia, d, 1e-9);
  if (tiny) {
    EXPECT_TRUE(std::isfinite(*tiny));
  }
  EXPECT_THROW(reconstruct_view(eia, d, M_PI / 2, 0.0), std::invalid_argument);
  EXPECT_THROW(reconstruct_plane(eia, d, INFINITY, array_grid(d, 0.3)), std::invalid_argument);
  EXPECT_THROW(array_grid(d, 0.0), std::invalid_argument);
  ImageRGBA8 wrong_size(10, 10);
  EXPECT_THROW(reconstruct_view(wrong_size, d, 0, 0), std::invalid_argument);
  const ImageRGBA8 plane = reconstruct_plane(eia, d, 1e-9, array_grid(d, 0.3));
  EXPECT_EQ(plane.pixels.size(), std::size_t(plane.width) * plane.height * 4);
}

}  // namespace
}  // namespace lippmann::render
