#include "render/layer_sampling.h"

#include <algorithm>
#include <cmath>

namespace lippmann::render {
namespace {

// t: position on the layer in texels from its first edge (may be anything).
AxisSampling sample_axis(const RayAxis& axis, double z, int texels,
                         double (*to_texels)(double pos, double edge, double scale), double edge, double scale) {
  AxisSampling s;
  const int n = axis.size();
  s.t0.assign(n, 0);
  s.t1.assign(n, 0);
  s.weight.assign(n, 0.0f);
  s.inside.assign(n, 0);
  s.texel_min = texels;
  int run_begin = -1;
  for (int k = 0; k < n; ++k) {
    bool in = false;
    if (axis.valid(k)) {
      const double t = to_texels(axis.lens_mm[k] + axis.slope[k] * z, edge, scale);
      if (t >= 0.0 && t < double(texels)) {  // false for NaN and infinities
        in = true;
        const double u = t - 0.5;  // texel centres at integer + 0.5
        const double f = std::floor(u);
        const int i = int(f);
        s.t0[k] = std::clamp(i, 0, texels - 1);
        s.t1[k] = std::clamp(i + 1, 0, texels - 1);
        s.weight[k] = float(u - f);
        s.texel_min = std::min(s.texel_min, s.t0[k]);
        s.texel_max = std::max(s.texel_max, s.t1[k]);
      }
    }
    s.inside[k] = in ? 1 : 0;
    if (in && run_begin < 0) run_begin = k;
    if (!in && run_begin >= 0) {
      s.runs.emplace_back(run_begin, k);
      run_begin = -1;
    }
  }
  if (run_begin >= 0) s.runs.emplace_back(run_begin, n);
  if (s.runs.empty()) s.texel_min = 0;
  return s;
}

double x_to_texels(double x, double left, double texels_per_mm) {
  return (x - left) * texels_per_mm;
}
double y_to_texels(double y, double top, double texels_per_mm) {
  return (top - y) * texels_per_mm;
}

std::pair<int, int> pixel_span(const AxisSampling& s, int n) {
  if (s.runs.empty()) return {0, 0};
  return {s.runs.front().first / n, (s.runs.back().second - 1) / n + 1};
}

}  // namespace

LayerSampling sample_layer(const RayGeometry& g, const Layer& layer) {
  LayerSampling out;
  const int tw = layer.image->width, th = layer.image->height;
  out.cols = sample_axis(g.cols, layer.depth_mm, tw, x_to_texels, layer.center_x_mm - 0.5 * layer.width_mm,
                         tw / layer.width_mm);
  out.rows = sample_axis(g.rows, layer.depth_mm, th, y_to_texels, layer.center_y_mm + 0.5 * layer.height_mm,
                         th / layer.height_mm);
  return out;
}

PixelRect footprint(const LayerSampling& s, int supersample) {
  if (!s.cols.any() || !s.rows.any()) return {};
  const auto [c0, c1] = pixel_span(s.cols, supersample);
  const auto [r0, r1] = pixel_span(s.rows, supersample);
  return {c0, c1, r0, r1};
}

bool footprints_intersect(const LayerSampling& a, const LayerSampling& b) {
  auto axis_meets = [](const AxisSampling& x, const AxisSampling& y) {
    for (std::size_t k = 0; k < x.inside.size(); ++k)
      if (x.inside[k] && y.inside[k]) return true;
    return false;
  };
  return axis_meets(a.cols, b.cols) && axis_meets(a.rows, b.rows);
}

}  // namespace lippmann::render
