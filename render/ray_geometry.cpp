#include "render/ray_geometry.h"

#include <cmath>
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

std::shared_ptr<const RotatedGeometry> make_rotated(const DisplayParams& d, int n, bool vd) {
  auto r = std::make_shared<RotatedGeometry>();
  const LensGrid grid(d, vd);
  r->lens_nx = d.lens_nx;
  r->lens_ny = d.lens_ny;
  r->gap_mm = d.gap_mm;
  r->centers.resize(std::size_t(d.lens_nx) * std::size_t(d.lens_ny));
  r->cell_centers.resize(r->centers.size());
  for (int j = 0; j < d.lens_ny; ++j)
    for (int i = 0; i < d.lens_nx; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(d.lens_nx) + std::size_t(i);
      r->centers[k] = grid.center(i, j);
      r->cell_centers[k] = grid.cell_center(i, j);
    }
  const double ex = 0.5 * elemental_pitch_x_mm(d, vd), ey = 0.5 * elemental_pitch_y_mm(d, vd);
  const double c = std::abs(grid.cos_theta()), s = std::abs(grid.sin_theta());
  r->cell_half_x_mm = ex * c + ey * s;
  r->cell_half_y_mm = ex * s + ey * c;
  r->panel_left_mm = pixel_center_x_mm(d, -0.5);
  r->panel_top_mm = pixel_center_y_mm(d, -0.5);
  r->pixel_pitch_mm = d.pixel_pitch_mm;
  r->sample_x.resize(std::size_t(d.panel_w_px) * std::size_t(n));
  r->sample_y.resize(std::size_t(d.panel_h_px) * std::size_t(n));
  for (int p = 0; p < d.panel_w_px; ++p)
    for (int k = 0; k < n; ++k)
      r->sample_x[std::size_t(p) * std::size_t(n) + std::size_t(k)] = pixel_center_x_mm(d, p + (k + 0.5) / n - 0.5);
  for (int p = 0; p < d.panel_h_px; ++p)
    for (int k = 0; k < n; ++k)
      r->sample_y[std::size_t(p) * std::size_t(n) + std::size_t(k)] = pixel_center_y_mm(d, p + (k + 0.5) / n - 0.5);
  r->lens.resize(std::size_t(d.panel_w_px) * std::size_t(d.panel_h_px));
  for (int row = 0; row < d.panel_h_px; ++row) {
    const double y = pixel_center_y_mm(d, row);
    for (int col = 0; col < d.panel_w_px; ++col) {
      const LensCell cell = grid.cell(pixel_center_x_mm(d, col), y);
      r->lens[std::size_t(row) * std::size_t(d.panel_w_px) + std::size_t(col)] =
          cell.valid() ? cell.j * d.lens_nx + cell.i : -1;
    }
  }
  return r;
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
  if (is_rotated(d)) {
    g.rotated = make_rotated(d, supersample, vd);
    return g;
  }
  g.cols = make_axis(
      d.panel_w_px, supersample, d.gap_mm, [&](double c) { return pixel_center_x_mm(d, c); },
      [&](double x) { return lens_index_x(d, x, vd); }, [&](int i) { return lens_center_x_mm(d, i); });
  g.rows = make_axis(
      d.panel_h_px, supersample, d.gap_mm, [&](double r) { return pixel_center_y_mm(d, r); },
      [&](double y) { return lens_index_y(d, y, vd); }, [&](int j) { return lens_center_y_mm(d, j); });
  return g;
}

}  // namespace lippmann::render
