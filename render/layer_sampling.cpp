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
    if (axis.valid(k) && bilinear_taps(to_texels(axis.lens_mm[k] + axis.slope[k] * z, edge, scale), texels, s.t0[k],
                                       s.t1[k], s.weight[k])) {
      in = true;
      s.texel_min = std::min(s.texel_min, s.t0[k]);
      s.texel_max = std::max(s.texel_max, s.t1[k]);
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

// Where the rays of a rotated grid meet the layer, and which pixels can be
// among them: lens L's pixel centres lie within its cell's centre +- the
// cell's half extent h, and their sub-samples within half a pixel pp of the
// centre, so its rays reach depth z within c + (c - cc) z / g +- (h + pp / 2) |z| / g;
// a lens whose box meets the layer's rectangle contributes its cell's pixel
// box (one pixel of margin).
RotatedSampling sample_rotated(const RayGeometry& g, const Layer& layer) {
  const RotatedGeometry& r = *g.rotated;
  RotatedSampling s;
  const double z = layer.depth_mm, zg = z / r.gap_mm;
  const double left = layer.center_x_mm - 0.5 * layer.width_mm, top = layer.center_y_mm + 0.5 * layer.height_mm;
  const double sx = layer.image->width / layer.width_mm, sy = layer.image->height / layer.height_mm;
  s.lens_tx.assign(r.centers.size(), 0.0);
  s.lens_ty.assign(r.centers.size(), 0.0);
  for (std::size_t k = 0; k < r.centers.size(); ++k) {
    s.lens_tx[k] = (r.centers[k].x + r.centers[k].x * zg - left) * sx;
    s.lens_ty[k] = (top - (r.centers[k].y + r.centers[k].y * zg)) * sy;
  }
  s.col_tx.assign(r.sample_x.size(), 0.0);
  s.row_ty.assign(r.sample_y.size(), 0.0);
  for (std::size_t k = 0; k < r.sample_x.size(); ++k) s.col_tx[k] = -r.sample_x[k] * zg * sx;
  for (std::size_t k = 0; k < r.sample_y.size(); ++k) s.row_ty[k] = r.sample_y[k] * zg * sy;

  const double right = left + layer.width_mm, bottom = top - layer.height_mm;
  const double sub = 0.5 * r.pixel_pitch_mm;  // a sub-sample's reach beyond its pixel centre (N > 1)
  const double ex = (r.cell_half_x_mm + sub) * std::abs(zg), ey = (r.cell_half_y_mm + sub) * std::abs(zg);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;  // panel mm of the pixels that can hit
  for (std::size_t k = 0; k < r.centers.size(); ++k) {
    const PointMm c = r.centers[k], cc = r.cell_centers[k];
    const double x = c.x + (c.x - cc.x) * zg, y = c.y + (c.y - cc.y) * zg;
    if (!(x - ex <= right && x + ex >= left && y - ey <= top && y + ey >= bottom)) continue;  // NaN: no hit
    x0 = std::min(x0, cc.x - r.cell_half_x_mm);
    x1 = std::max(x1, cc.x + r.cell_half_x_mm);
    y0 = std::min(y0, cc.y - r.cell_half_y_mm);
    y1 = std::max(y1, cc.y + r.cell_half_y_mm);
  }
  if (x0 > x1) return s;
  // Pixels whose centres lie in [x0, x1] x [y0, y1], one pixel of margin.
  const double pp = r.pixel_pitch_mm;
  auto clamp_to = [](double v, int hi) { return int(std::clamp(v, 0.0, double(hi))); };
  s.rect.c0 = clamp_to(std::floor((x0 - r.panel_left_mm) / pp - 0.5) - 1.0, g.width);
  s.rect.c1 = clamp_to(std::ceil((x1 - r.panel_left_mm) / pp - 0.5) + 2.0, g.width);
  s.rect.r0 = clamp_to(std::floor((r.panel_top_mm - y1) / pp - 0.5) - 1.0, g.height);
  s.rect.r1 = clamp_to(std::ceil((r.panel_top_mm - y0) / pp - 0.5) + 2.0, g.height);
  return s;
}

// Whether one sub-sample ray of a rotated grid meets the layer.
bool rotated_hit(const RotatedSampling& s, int lens, std::size_t kc, std::size_t kr, int tw, int th) {
  const double tx = s.lens_tx[std::size_t(lens)] + s.col_tx[kc];
  const double ty = s.lens_ty[std::size_t(lens)] + s.row_ty[kr];
  return tx >= 0.0 && tx < double(tw) && ty >= 0.0 && ty < double(th);
}

}  // namespace

LayerSampling sample_layer(const RayGeometry& g, const Layer& layer) {
  LayerSampling out;
  if (g.rotated) {
    out.rotated = sample_rotated(g, layer);
    return out;
  }
  const int tw = layer.image->width, th = layer.image->height;
  out.cols = sample_axis(g.cols, layer.depth_mm, tw, x_to_texels, layer.center_x_mm - 0.5 * layer.width_mm,
                         tw / layer.width_mm);
  out.rows = sample_axis(g.rows, layer.depth_mm, th, y_to_texels, layer.center_y_mm + 0.5 * layer.height_mm,
                         th / layer.height_mm);
  return out;
}

PixelRect footprint(const LayerSampling& s, int supersample) {
  if (!s.rotated.lens_tx.empty()) return s.rotated.rect;
  if (!s.cols.any() || !s.rows.any()) return {};
  const auto [c0, c1] = pixel_span(s.cols, supersample);
  const auto [r0, r1] = pixel_span(s.rows, supersample);
  return {c0, c1, r0, r1};
}

bool footprints_intersect(const RayGeometry& g, const Layer& la, const LayerSampling& a, const Layer& lb,
                          const LayerSampling& b) {
  if (g.rotated) {
    // Pixel by pixel (centre rays) over the boxes' intersection.
    const PixelRect& ra = a.rotated.rect;
    const PixelRect& rb = b.rotated.rect;
    const int c0 = std::max(ra.c0, rb.c0), c1 = std::min(ra.c1, rb.c1);
    const int r0 = std::max(ra.r0, rb.r0), r1 = std::min(ra.r1, rb.r1);
    const std::size_t n = std::size_t(g.supersample), mid = n / 2;
    for (int row = r0; row < r1; ++row)
      for (int col = c0; col < c1; ++col) {
        const int lens = g.rotated->lens[std::size_t(row) * std::size_t(g.width) + std::size_t(col)];
        if (lens < 0) continue;
        const std::size_t kc = std::size_t(col) * n + mid, kr = std::size_t(row) * n + mid;
        if (rotated_hit(a.rotated, lens, kc, kr, la.image->width, la.image->height) &&
            rotated_hit(b.rotated, lens, kc, kr, lb.image->width, lb.image->height))
          return true;
      }
    return false;
  }
  auto axis_meets = [](const AxisSampling& x, const AxisSampling& y) {
    for (std::size_t k = 0; k < x.inside.size(); ++k)
      if (x.inside[k] && y.inside[k]) return true;
    return false;
  };
  return axis_meets(a.cols, b.cols) && axis_meets(a.rows, b.rows);
}

}  // namespace lippmann::render
