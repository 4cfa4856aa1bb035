#pragma once
// Where each display ray meets one layer, per axis: the texel pair and weight
// for bilinear sampling, and which rays hit the layer at all. Because the ray
// geometry is separable (ray_geometry.h), a layer's footprint on the panel is
// the product of a column set and a row set.

#include <cmath>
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

/// Bounding box, in panel pixels [c0, c1) x [r0, r1), of the pixels whose rays
/// hit the layer. Empty (c0 == c1) when no ray does.
struct PixelRect {
  int c0 = 0, c1 = 0, r0 = 0, r1 = 0;
  bool empty() const { return c0 >= c1 || r0 >= r1; }
};

/// A layer seen through a rotated grid (RotatedGeometry): sub-sample (kc, kr)
/// of a pixel of lens L meets the layer at texel position
/// (lens_tx[L] + col_tx[kc], lens_ty[L] + row_ty[kr]), from the ray
/// c + (c - p) z / g = c (1 + z / g) - p z / g: a per-lens term and a per-axis
/// panel term, so one layer costs lenses + columns + rows entries, not pixels.
struct RotatedSampling {
  std::vector<double> lens_tx, lens_ty;  // per lens
  std::vector<double> col_tx, row_ty;    // per sub-sample column / row
  PixelRect rect;                        // every pixel whose rays can meet the layer (a superset)
};

struct LayerSampling {
  AxisSampling cols, rows;  // separable grid
  RotatedSampling rotated;  // rotated grid (RayGeometry::rotated set)
};

/// The layer covers x in [cx - w/2, cx + w/2), y in (cy - h/2, cy + h/2]; texel
/// (0, 0) is its top-left corner. A ray whose intersection is not finite (a
/// layer so far away that the arithmetic overflows) counts as outside.
LayerSampling sample_layer(const RayGeometry& g, const Layer& layer);

/// For a rotated grid, a box that holds every such pixel (some of its pixels
/// may miss the layer): enough for recomputing a moved layer's pixels.
PixelRect footprint(const LayerSampling& s, int supersample);

/// True when some display ray passes through both layers' rectangles.
bool footprints_intersect(const RayGeometry& g, const Layer& la, const LayerSampling& a, const Layer& lb,
                          const LayerSampling& b);

/// Texel position along one axis to the bilinear taps: false outside
/// [0, texels) (and for NaN); else t0, t1 (clamped to the edge) and the
/// weight of t1. Every sampler of a layer uses this rule.
inline bool bilinear_taps(double t, int texels, int& t0, int& t1, float& weight);

inline bool bilinear_taps(double t, int texels, int& t0, int& t1, float& weight) {
  if (!(t >= 0.0 && t < double(texels))) return false;  // false for NaN and infinities
  const double u = t - 0.5;                             // texel centres at integer + 0.5
  const double f = std::floor(u);
  const int i = int(f);
  t0 = i < 0 ? 0 : (i > texels - 1 ? texels - 1 : i);
  t1 = i + 1 > texels - 1 ? texels - 1 : i + 1;
  weight = float(u - f);
  return true;
}

}  // namespace lippmann::render
