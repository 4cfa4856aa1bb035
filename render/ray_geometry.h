#pragma once
// Per-pixel display-ray geometry, computed once per display (and supersampling
// factor). The display ray of a panel point through its lens centre is
// separable: its x at depth z depends on the column only and its y on the row
// only (docs/geometry.md, "The display ray": x = x_L + (x_L - x_p) z / g). So
// the whole panel is described by one table per axis, of W*N and H*N entries,
// not W*H.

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

struct RayGeometry {
  int width = 0, height = 0;  // panel pixels
  int supersample = 1;        // N: sub-samples per pixel along each axis
  bool viewer_distance = false;
  RayAxis cols, rows;
};

/// Sub-sample s of N sits at (s + 0.5) / N - 0.5 pixels from the pixel centre.
/// The lens is chosen by the pixel centre, so all sub-rays of a pixel pass
/// through the same lens (the pixel is one emitter behind one lenslet).
RayGeometry make_ray_geometry(const DisplayParams& d, int supersample, bool use_viewer_distance);

}  // namespace lippmann::render
