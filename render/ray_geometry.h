#pragma once
// Per-pixel display-ray geometry, computed once per display (and supersampling
// factor). The display ray of a panel point through its lens centre is
// separable: its x at depth z depends on the column only and its y on the row
// only (docs/geometry.md, "The display ray": x = x_L + (x_L - x_p) z / g). So
// the whole panel is described by one table per axis, of W*N and H*N entries,
// not W*H.

#include <memory>
#include <vector>

#include "render/display.h"

namespace lippmann::render {

/// One axis of the ray table. Entry k = pixel * N + s is sub-sample s of that
/// pixel (s = 0 for N = 1); its ray is at `lens_mm[k] + slope[k] * z` at depth
/// z (x for the column axis, y, upward, for the row axis).
struct RayAxis {
  std::vector<double> lens_mm;
  std::vector<double> slope;  // (lens centre - sample position) / g
  std::vector<int> lens;      // lens index of the pixel (by its centre), -1 outside the array

  bool valid(int k) const { return lens[k] >= 0; }
  int size() const { return int(lens.size()); }
};

/// The rays of a rotated lens grid (DisplayParams::rotation_deg != 0), which
/// are not separable: the lens of a pixel depends on its column and its row.
/// Per panel pixel its lens (chosen by the pixel centre, LensGrid::cell), per
/// lens its centre, per sub-sample column and row its panel position (the
/// panel itself is not rotated, so x depends on the column only and y on the
/// row only). The ray of sub-sample (kc, kr) of a pixel with lens centre c is
/// at c + (c - (sample_x[kc], sample_y[kr])) z / g at depth z.
struct RotatedGeometry {
  int lens_nx = 0, lens_ny = 0;
  double gap_mm = 0.0;
  std::vector<int> lens;         // width * height, row-major: j * lens_nx + i, -1 outside the array
  std::vector<PointMm> centers;  // lens_nx * lens_ny lens centres, display frame
  std::vector<double> sample_x;  // width * N: sub-sample column k = col * N + s
  std::vector<double> sample_y;  // height * N: sub-sample row k = row * N + s
  /// Half the extent of one (rotated) elemental cell along x and y, in mm:
  /// every pixel centre of a lens lies within its cell's centre +- these.
  double cell_half_x_mm = 0.0, cell_half_y_mm = 0.0;
  std::vector<PointMm> cell_centers;  // lens_nx * lens_ny (differ from `centers` with a finite viewer)
  /// The panel's left and top edges and pixel pitch, in mm: pixel (col, row)
  /// has its centre at (left + (col + 0.5) pp, top - (row + 0.5) pp).
  double panel_left_mm = 0.0, panel_top_mm = 0.0, pixel_pitch_mm = 1.0;
};

struct RayGeometry {
  int width = 0, height = 0;  // panel pixels
  int supersample = 1;        // N: sub-samples per pixel along each axis
  bool viewer_distance = false;
  RayAxis cols, rows;  // the separable tables; empty when `rotated` is set
  /// Set when the lens grid is rotated: the per-pixel table replaces cols/rows.
  std::shared_ptr<const RotatedGeometry> rotated;
};

/// Sub-sample s of N sits at (s + 0.5) / N - 0.5 pixels from the pixel centre.
/// The lens is chosen by the pixel centre, so all sub-rays of a pixel pass
/// through the same lens (the pixel is one emitter behind one lenslet).
/// A rotated grid (is_rotated(d)) gets the per-pixel table, any other the
/// separable one: rotation 0 costs nothing.
RayGeometry make_ray_geometry(const DisplayParams& d, int supersample, bool use_viewer_distance);

}  // namespace lippmann::render
