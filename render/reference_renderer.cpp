#include "render/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lippmann::render {
namespace {

struct Sample {
  double r, g, b, a;
};

// Bilinear sample of the layer at (x, y) mm; nullopt-like: a = -1 outside.
bool sample(const Layer& l, bool alpha, double x, double y, Sample& out) {
  const ImageRGBA8& im = *l.image;
  const double tx = (x - (l.center_x_mm - 0.5 * l.width_mm)) * (im.width / l.width_mm);
  const double ty = ((l.center_y_mm + 0.5 * l.height_mm) - y) * (im.height / l.height_mm);
  if (!(tx >= 0.0 && tx < im.width && ty >= 0.0 && ty < im.height)) return false;
  const double u = tx - 0.5, v = ty - 0.5;
  const int i = int(std::floor(u)), j = int(std::floor(v));
  const double fu = float(u - i), fv = float(v - j);  // the fast path keeps weights as float
  const int i0 = std::clamp(i, 0, im.width - 1), i1 = std::clamp(i + 1, 0, im.width - 1);
  const int j0 = std::clamp(j, 0, im.height - 1), j1 = std::clamp(j + 1, 0, im.height - 1);
  auto texel = [&](int c, int r) {
    const std::uint8_t* p = im.at(c, r);
    const double a = alpha ? p[3] / 255.0 : 1.0;
    return Sample{p[0] / 255.0 * a, p[1] / 255.0 * a, p[2] / 255.0 * a, a};
  };
  const Sample s00 = texel(i0, j0), s10 = texel(i1, j0), s01 = texel(i0, j1), s11 = texel(i1, j1);
  auto mix = [&](double a00, double a10, double a01, double a11) {
    const double top = a00 + (a10 - a00) * fu, bottom = a01 + (a11 - a01) * fu;
    return top + (bottom - top) * fv;
  };
  out = {mix(s00.r, s10.r, s01.r, s11.r), mix(s00.g, s10.g, s01.g, s11.g), mix(s00.b, s10.b, s01.b, s11.b),
         mix(s00.a, s10.a, s01.a, s11.a)};
  return true;
}

}  // namespace

ImageRGBA8 render_reference(const Scene& scene, const Effects& fx) {
  const DisplayParams& d = scene.display;
  const int n = fx.supersample;
  std::vector<const Layer*> layers;
  for (const Layer& l : scene.layers) layers.push_back(&l);
  std::stable_sort(layers.begin(), layers.end(),
                   [](const Layer* a, const Layer* b) { return a->depth_mm > b->depth_mm; });
  ImageRGBA8 out(d.panel_w_px, d.panel_h_px);
  const LensGrid grid(d, fx.viewer_distance);  // rotation included (docs/registration.md)
  for (int row = 0; row < d.panel_h_px; ++row) {
    for (int col = 0; col < d.panel_w_px; ++col) {
      std::uint8_t* o = out.at(col, row);
      o[3] = 255;
      const LensCell cell = grid.cell(pixel_center_x_mm(d, col), pixel_center_y_mm(d, row));
      if (!cell.valid()) continue;  // outside the lens array: black
      const PointMm lens = grid.center(cell.i, cell.j);
      const double xl = lens.x, yl = lens.y;
      double r = 0, g = 0, b = 0;
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const double xp = pixel_center_x_mm(d, col + (sx + 0.5) / n - 0.5);
          const double yp = pixel_center_y_mm(d, row + (sy + 0.5) / n - 0.5);
          double ar = 0, ag = 0, ab = 0, aa = 0;
          for (const Layer* l : layers) {
            const double z = l->depth_mm;
            const double x = xl + (xl - xp) / d.gap_mm * z, y = yl + (yl - yp) / d.gap_mm * z;
            Sample s;
            if (fx.occlusion && aa >= 1.0) break;
            if (!sample(*l, fx.alpha, x, y, s)) continue;
            const double t = fx.occlusion ? 1.0 - aa : 1.0;
            ar += t * s.r;
            ag += t * s.g;
            ab += t * s.b;
            aa += t * s.a;
          }
          r += ar;
          g += ag;
          b += ab;
        }
      }
      auto byte = [&](double v) { return std::uint8_t(std::clamp(v / (n * n) * 255.0 + 0.5, 0.0, 255.0)); };
      o[0] = byte(r);
      o[1] = byte(g);
      o[2] = byte(b);
    }
  }
  return out;
}

}  // namespace lippmann::render
