#include "render/ray_geometry.h"

#include <stdexcept>

namespace lippmann::render {
namespace {

template <class PixelPos, class LensIndex, class LensPos>
RayAxis make_axis(int pixels, int n, double gap_mm, PixelPos pixel_pos, LensIndex lens_index, LensPos lens_pos) {
  RayAxis a;
  const std::size_t size = std::size_t(pixels) * std::size_t(n);
  a.lens_mm.resize(size);
  a.slope.resize(size);
  a.lens.resize(size);
  for (int p = 0; p < pixels; ++p) {
    const int lens = lens_index(pixel_pos(double(p)));
    const double lens_mm = lens >= 0 ? lens_pos(lens) : 0.0;
    for (int s = 0; s < n; ++s) {
      const std::size_t k = std::size_t(p) * std::size_t(n) + std::size_t(s);
      const double sample_mm = pixel_pos(double(p) + (s + 0.5) / n - 0.5);
      a.lens[k] = lens;
      a.lens_mm[k] = lens_mm;
      a.slope[k] = lens >= 0 ? (lens_mm - sample_mm) / gap_mm : 0.0;
    }
  }
  return a;
}

}  // namespace

RayGeometry make_ray_geometry(const DisplayParams& d, int supersample, bool use_viewer_distance) {
  if (supersample < 1 || supersample > 16) throw std::invalid_argument("supersample must be between 1 and 16");
  RayGeometry g;
  g.width = d.panel_w_px;
  g.height = d.panel_h_px;
  g.supersample = supersample;
  g.viewer_distance = use_viewer_distance && d.viewer_distance_mm.has_value();
  const bool vd = g.viewer_distance;
  g.cols = make_axis(
      d.panel_w_px, supersample, d.gap_mm, [&](double c) { return pixel_center_x_mm(d, c); },
      [&](double x) { return lens_index_x(d, x, vd); }, [&](int i) { return lens_center_x_mm(d, i); });
  g.rows = make_axis(
      d.panel_h_px, supersample, d.gap_mm, [&](double r) { return pixel_center_y_mm(d, r); },
      [&](double y) { return lens_index_y(d, y, vd); }, [&](int j) { return lens_center_y_mm(d, j); });
  return g;
}

}  // namespace lippmann::render
