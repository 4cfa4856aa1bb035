#include "render/alignment_pattern.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace lippmann::render {

PanelPixel pixel_at(const DisplayParams& d, double x_mm, double y_mm) {
  // Inverse of pixel_center_x_mm / _y_mm: pixel col spans
  // [(col - W/2) pp + ox, (col + 1 - W/2) pp + ox); rows count downward.
  const double u = (x_mm - d.panel_offset_x_mm) / d.pixel_pitch_mm + 0.5 * d.panel_w_px;
  const double v = 0.5 * d.panel_h_px - (y_mm - d.panel_offset_y_mm) / d.pixel_pitch_mm;
  return {static_cast<long long>(std::floor(u)), static_cast<long long>(std::floor(v))};
}

PointMm cell_center(const DisplayParams& d, const LensGrid& grid, int i, int j, bool use_viewer_distance) {
  const double a = (i + 0.5 - 0.5 * d.lens_nx) * elemental_pitch_x_mm(d, use_viewer_distance);
  const double b = (0.5 * d.lens_ny - j - 0.5) * elemental_pitch_y_mm(d, use_viewer_distance);
  const double c = grid.cos_theta(), s = grid.sin_theta();
  return {a * c - b * s, a * s + b * c};
}

ImageRGBA8 alignment_pattern(const DisplayParams& d, bool use_viewer_distance) {
  if (const auto issues = validate(d); !issues.empty())
    throw std::invalid_argument("alignment pattern: " + to_string(issues.front()));
  ImageRGBA8 img(d.panel_w_px, d.panel_h_px);
  for (std::size_t k = 3; k < img.pixels.size(); k += 4) img.pixels[k] = 255;
  const LensGrid grid(d, use_viewer_distance);
  for (int j = 0; j < d.lens_ny; ++j)
    for (int i = 0; i < d.lens_nx; ++i) {
      const PointMm c = cell_center(d, grid, i, j, use_viewer_distance);
      const PanelPixel p = pixel_at(d, c.x, c.y);
      if (p.col < 0 || p.row < 0 || p.col >= d.panel_w_px || p.row >= d.panel_h_px) continue;
      const int col = int(p.col), row = int(p.row);
      if (grid.cell(pixel_center_x_mm(d, col), pixel_center_y_mm(d, row)) != LensCell{i, j}) continue;
      std::memset(img.at(col, row), 255, 4);
    }
  return img;
}

}  // namespace lippmann::render
