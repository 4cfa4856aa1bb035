// The alignment pattern (render/alignment_pattern.h): one lit pixel per lens,
// where the display model puts the lens centre, nothing outside the array;
// and what a misregistered sheet shows through it (the fringe periods that
// docs/alignment.md tells the user to read).

#include "render/alignment_pattern.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <utility>
#include <vector>

#include "render/registration.h"

namespace lippmann::render {
namespace {

bool lit(const ImageRGBA8& img, int col, int row) {
  const std::uint8_t* p = img.at(col, row);
  return p[0] == 255 && p[1] == 255 && p[2] == 255 && p[3] == 255;
}

std::set<std::pair<int, int>> lit_pixels(const ImageRGBA8& img) {
  std::set<std::pair<int, int>> out;
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c) {
      const std::uint8_t* p = img.at(c, r);
      if (lit(img, c, r)) {
        out.insert({c, r});
      } else {
        EXPECT_TRUE(p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 255) << c << "," << r;
      }
    }
  return out;
}

/// The expected pixel of lens (i, j), computed from docs/geometry.md's
/// formulas directly: lens centre (i + 0.5 - Nx/2) p, (Ny/2 - j - 0.5) p on
/// the grid's axes, turned by the rotation; the pixel whose span holds it.
std::pair<long long, long long> expected_pixel(const DisplayParams& d, int i, int j, double scale = 1.0) {
  const double px = d.lens_pitch_px ? (*d.lens_pitch_px)[0] * d.pixel_pitch_mm : d.lens_pitch_mm;
  const double py = d.lens_pitch_px ? (*d.lens_pitch_px)[1] * d.pixel_pitch_mm : d.lens_pitch_mm;
  const double a = (i + 0.5 - d.lens_nx / 2.0) * px * scale, b = (d.lens_ny / 2.0 - j - 0.5) * py * scale;
  const double t = d.rotation_deg * M_PI / 180;
  const double x = a * std::cos(t) - b * std::sin(t), y = a * std::sin(t) + b * std::cos(t);
  return {static_cast<long long>(std::floor((x - d.panel_offset_x_mm) / d.pixel_pitch_mm + d.panel_w_px / 2.0)),
          static_cast<long long>(std::floor(d.panel_h_px / 2.0 - (y - d.panel_offset_y_mm) / d.pixel_pitch_mm))};
}

/// Every lens whose centre pixel is on the panel has exactly that pixel lit,
/// and nothing else is lit; every lit pixel's centre lies inside the array.
void expect_one_per_lens(const DisplayParams& d, bool vd = false, double scale = 1.0) {
  const ImageRGBA8 img = alignment_pattern(d, vd);
  ASSERT_EQ(img.width, d.panel_w_px);
  ASSERT_EQ(img.height, d.panel_h_px);
  const std::set<std::pair<int, int>> got = lit_pixels(img);
  std::set<std::pair<int, int>> want;
  for (int j = 0; j < d.lens_ny; ++j)
    for (int i = 0; i < d.lens_nx; ++i) {
      const auto [c, r] = expected_pixel(d, i, j, scale);
      if (c >= 0 && r >= 0 && c < d.panel_w_px && r < d.panel_h_px) {
        EXPECT_TRUE(want.insert({int(c), int(r)}).second) << "two lenses on one pixel: " << i << "," << j;
      }
    }
  EXPECT_EQ(got, want);
  EXPECT_GT(got.size(), 0u);
  const LensGrid grid(d, vd);
  for (const auto& [c, r] : got)
    EXPECT_TRUE(grid.cell(pixel_center_x_mm(d, c), pixel_center_y_mm(d, r)).valid()) << c << "," << r;
}

TEST(AlignmentPattern, OneLitPixelPerLensAtRotationZeroOnTheSeedPanel) {
  const DisplayParams d;  // 150 x 150 lenses of 6.8 px; the array is taller than the panel
  expect_one_per_lens(d);
  const std::set<std::pair<int, int>> got = lit_pixels(alignment_pattern(d, false));
  // Rows: 121.92 mm of panel over 1.08 mm lenses: the 112 middle rows (56 each side of the centre).
  EXPECT_EQ(got.size(), 150u * 112u);
  // Lens (0, 19) of the seed: centre x = -74.5 * 1.08 = -80.46 mm -> col floor(-506.83 + 512) = 5;
  // y = (75 - 19 - 0.5) * 1.08 = 59.94 mm -> row floor(384 - 377.57) = 6.
  EXPECT_TRUE(lit(alignment_pattern(d, false), 5, 6));
}

TEST(AlignmentPattern, ARotatedGridMeasuredPitchAndOffset) {
  DisplayParams d;
  d.rotation_deg = 2.0;
  expect_one_per_lens(d);
  d.rotation_deg = -0.7;
  d.lens_pitch_px = std::array<double, 2>{6.81, 6.79};
  d.panel_offset_x_mm = 0.3;
  d.panel_offset_y_mm = -0.11;
  expect_one_per_lens(d);
}

TEST(AlignmentPattern, FortyFiveDegrees) {
  DisplayParams d;
  d.lens_nx = d.lens_ny = 100;
  d.rotation_deg = 45.0;
  expect_one_per_lens(d);
  d.rotation_deg = -45.0;
  expect_one_per_lens(d);
  // The smallest pitch for which every lens is sure of its pixel: sqrt(2) px.
  d.lens_pitch_px = std::array<double, 2>{1.42, 1.42};
  d.rotation_deg = 45.0;
  expect_one_per_lens(d);
}

TEST(AlignmentPattern, ATinyRotationIsTheUnrotatedPatternExceptOnExactBoundaries) {
  DisplayParams d;
  const std::set<std::pair<int, int>> zero = lit_pixels(alignment_pattern(d, false));
  for (double deg : {1e-9, -1e-9}) {
    d.rotation_deg = deg;  // the rotated code path, centres moved by 1.5e-9 mm at most
    expect_one_per_lens(d);
    const std::set<std::pair<int, int>> tiny = lit_pixels(alignment_pattern(d, false));
    // The seed's pitch is 864/127 px: lens columns 11 and 138 have their
    // centres exactly on a pixel boundary (x = -+68.58 mm = -+432 px), where
    // a nanometre decides. Every other lens keeps its pixel.
    std::vector<std::pair<int, int>> moved;
    std::set_symmetric_difference(zero.begin(), zero.end(), tiny.begin(), tiny.end(), std::back_inserter(moved));
    EXPECT_LE(moved.size(), 2u * 2u * 112u) << deg;
    for (const auto& [c, r] : moved) EXPECT_NEAR(std::abs(pixel_center_x_mm(d, c)), 68.58, 0.16) << c << "," << r;
  }
}

TEST(AlignmentPattern, ALensCentreExactlyOnAPixelBoundaryLightsThePixelRightOfAndBelowIt) {
  // 0.25 mm pixels, 1 mm lenses (4 px), all binary fractions: every lens
  // centre lies exactly on a pixel corner. The defined choice, as lens cells
  // are half-open: the pixel to the right (x) and below (y).
  DisplayParams d;
  d.panel_w_px = 32;
  d.panel_h_px = 24;
  d.pixel_pitch_mm = 0.25;
  d.lens_pitch_mm = 1.0;
  d.lens_nx = 8;
  d.lens_ny = 6;
  const ImageRGBA8 img = alignment_pattern(d, false);
  std::set<std::pair<int, int>> want;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 8; ++i) want.insert({2 + 4 * i, 2 + 4 * j});
  EXPECT_EQ(lit_pixels(img), want);
  const PanelPixel p = pixel_at(d, -3.5, 2.5);  // lens (0, 0)'s centre
  EXPECT_EQ(p.col, 2);
  EXPECT_EQ(p.row, 2);
}

TEST(AlignmentPattern, NothingOutsideTheArrayAndLensesOffThePanelLightNothing) {
  DisplayParams d;
  d.lens_nx = 40;  // a small array in the middle of the panel
  d.lens_ny = 30;
  const std::set<std::pair<int, int>> got = lit_pixels(alignment_pattern(d, false));
  EXPECT_EQ(got.size(), 1200u);
  for (const auto& [c, r] : got) {
    EXPECT_LE(std::abs(pixel_center_x_mm(d, c)), 20 * 1.08);
    EXPECT_LE(std::abs(pixel_center_y_mm(d, r)), 15 * 1.08);
  }
  d.panel_offset_x_mm = 70;  // the panel moved: the array's left part is off it
  expect_one_per_lens(d);
  EXPECT_LT(lit_pixels(alignment_pattern(d, false)).size(), 1200u);
}

TEST(AlignmentPattern, AFiniteViewerSpreadsTheCellsByDPlusGOverD) {
  DisplayParams d;
  d.viewer_distance_mm = 300;
  expect_one_per_lens(d, true, 303.0 / 300.0);
  EXPECT_EQ(alignment_pattern(d, false).pixels, alignment_pattern(DisplayParams{}, false).pixels);
  EXPECT_NE(alignment_pattern(d, true).pixels, alignment_pattern(d, false).pixels);
}

TEST(AlignmentPattern, AnInvalidDisplayIsRefused) {
  DisplayParams d;
  d.rotation_deg = 50;
  EXPECT_THROW(alignment_pattern(d, false), std::invalid_argument);
}

// ------------------------------------------------------------------ the fringes

/// What a viewer straight in front sees through a sheet that really lies as
/// `truth` says, over a pattern drawn for `model`: lens (i, j) of the true
/// sheet looks lit when a lit pixel is within one pixel of the one under its
/// centre (the lens's spot on the panel, a pixel or two wide).
std::vector<std::vector<bool>> seen(const DisplayParams& model, const DisplayParams& truth) {
  const ImageRGBA8 img = alignment_pattern(model, false);
  const LensGrid grid(truth, false);
  std::vector<std::vector<bool>> out(std::size_t(truth.lens_ny), std::vector<bool>(std::size_t(truth.lens_nx)));
  for (int j = 0; j < truth.lens_ny; ++j)
    for (int i = 0; i < truth.lens_nx; ++i) {
      const PointMm c = grid.center(i, j);
      const PanelPixel p = pixel_at(truth, c.x, c.y);
      bool any = false;
      for (long long r = p.row - 1; r <= p.row + 1; ++r)
        for (long long q = p.col - 1; q <= p.col + 1; ++q)
          any = any || (q >= 0 && r >= 0 && q < img.width && r < img.height && lit(img, int(q), int(r)));
      out[std::size_t(j)][std::size_t(i)] = any;
    }
  return out;
}

/// Mean distance in lenses between the starts of successive lit runs.
double band_period(const std::vector<bool>& line) {
  std::vector<int> starts;
  for (std::size_t k = 1; k < line.size(); ++k)
    if (line[k] && !line[k - 1]) starts.push_back(int(k));
  if (starts.size() < 2) return 0;
  return double(starts.back() - starts.front()) / double(starts.size() - 1);
}

TEST(AlignmentPattern, ARegisteredSheetLooksEvenlyLitAndAnErrorMakesBandsOfPeriodPOverError) {
  DisplayParams truth;
  truth.rotation_deg = 0.4;
  truth.lens_pitch_px = std::array<double, 2>{6.83, 6.78};
  // Registered: every lens on the panel shows its lit pixel.
  int lit_lenses = 0, lenses = 0;
  for (const auto& row : seen(truth, truth))
    for (bool b : row) lit_lenses += b, ++lenses;
  EXPECT_GT(lit_lenses, lenses * 7 / 10);  // the rows off the panel (121.92 of 162 mm) are dark
  // Every lens whose centre is on the panel is lit.
  const auto even = seen(truth, truth);
  for (std::size_t j = 20; j < 130; ++j) EXPECT_EQ(std::count(even[j].begin(), even[j].end(), true), 150) << j;

  // Pitch 5 % off on x: bands across the rows, one every 1 / 0.05 = 20 lenses.
  DisplayParams model;  // the nominal 6.8031 px
  DisplayParams wide = model;
  wide.lens_pitch_px = std::array<double, 2>{1.08 / 0.15875 * 1.05, 1.08 / 0.15875};
  const auto pitch_bands = seen(model, wide);
  EXPECT_NEAR(band_period(pitch_bands[75]), 20.0, 1.0);
  // Rotation 0.05 rad: along a column the centres drift sideways by p delta
  // a lens: bands one every 1 / 0.05 = 20 lenses down the column.
  DisplayParams turned = model;
  turned.rotation_deg = 0.05 * 180 / M_PI;
  const auto rot_bands = seen(model, turned);
  std::vector<bool> column;
  for (int j = 20; j < 130; ++j) column.push_back(rot_bands[std::size_t(j)][75]);  // the rows on the panel
  EXPECT_NEAR(band_period(column), 20.0, 1.0);
}

}  // namespace
}  // namespace lippmann::render
