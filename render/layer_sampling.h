#pragma once
// Where each display ray meets one layer, per axis: the texel pair and weight
// for bilinear sampling, and which rays hit the layer at all. Because the ray
// geometry is separable (ray_geometry.h), a layer's footprint on the panel is
// the product of a column set and a row set.

#include <utility>
#include <vector>

#include "render/ray_geometry.h"
#include "render/scene.h"

namespace lippmann::render {

struct AxisSampling {
  std::vector<int> t0, t1;                // texel indices of the two bilinear taps (clamped to the edge)
  std::vector<float> weight;              // weight of t1
  std::vector<unsigned char> inside;      // the ray hits the layer's rectangle on this axis
  std::vector<std::pair<int, int>> runs;  // maximal [begin, end) ranges of `inside` entries
  int texel_min = 0, texel_max = -1;      // texels referenced by any inside entry

  bool any() const { return !runs.empty(); }
};

struct LayerSampling {
  AxisSampling cols, rows;
};

/// The layer covers x in [cx - w/2, cx + w/2), y in (cy - h/2, cy + h/2]; texel
/// (0, 0) is its top-left corner. A ray whose intersection is not finite (a
/// layer so far away that the arithmetic overflows) counts as outside.
LayerSampling sample_layer(const RayGeometry& g, const Layer& layer);

/// Bounding box, in panel pixels [c0, c1) x [r0, r1), of the pixels whose rays
/// hit the layer. Empty (c0 == c1) when no ray does.
struct PixelRect {
  int c0 = 0, c1 = 0, r0 = 0, r1 = 0;
  bool empty() const { return c0 >= c1 || r0 >= r1; }
};
PixelRect footprint(const LayerSampling& s, int supersample);

/// True when some display ray passes through both layers' rectangles.
bool footprints_intersect(const LayerSampling& a, const LayerSampling& b);

}  // namespace lippmann::render
