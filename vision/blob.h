#pragma once
// The hand region of a skin mask: connected components from run-length
// encoding (8-connectivity), moments, and the outer contour of one component.

#include <optional>
#include <vector>

#include "vision/geometry.h"
#include "vision/image.h"

namespace lippmann::vision {

/// Horizontal run of mask pixels [x0, x1) in one row.
struct Run {
  int row = 0, x0 = 0, x1 = 0;
  int label = 0;
};

/// One connected component: area, first-order moments, bounding box.
struct Blob {
  long long area_px = 0;
  Vec2 centroid;   ///< from the geometric moments m10/m00, m01/m00 (pixel centres at integers)
  PixelRect bbox;  ///< in mask coordinates
  Vec2 start;      ///< its top-left pixel: a pixel of the outer contour
};

/// Scratch memory reused between frames (no allocation in the steady state).
struct BlobWorkspace {
  std::vector<Run> runs;
  std::vector<int> parent;
  std::vector<long long> area;
  std::vector<double> sum_x, sum_y;
  std::vector<PixelRect> bbox;
  std::vector<int> first_run;
  std::vector<int> order;
  std::vector<Blob> found;
};

/// The largest 8-connected component of mask (nonzero = set) with at least
/// min_area_px pixels, or nothing.
std::optional<Blob> largest_component(const Mask& mask, long long min_area_px, BlobWorkspace& ws);

/// The max_count largest 8-connected components with at least min_area_px
/// pixels, largest first (equal areas: the one starting first in raster
/// order first). out is cleared; empty when there is none.
void largest_components(const Mask& mask, long long min_area_px, int max_count, BlobWorkspace& ws,
                        std::vector<Blob>& out);

/// Outer contour of the component containing start (its top-left pixel),
/// clockwise on screen (row down), 8-connected, each step one pixel. A single
/// pixel gives one point. Integer pixel coordinates in mask space.
void trace_outer_contour(const Mask& mask, int start_x, int start_y, std::vector<Vec2>& contour);

}  // namespace lippmann::vision
