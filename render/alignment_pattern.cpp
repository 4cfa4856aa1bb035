#include "render/alignment_pattern.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace lippmann::render {

PanelPixel pixel_at(const DisplayParams& d, double x_mm, double y_mm) {
  return {static_cast<long long>(std::floor(panel_col_of_x_mm(d, x_mm))),
          static_cast<long long>(std::floor(panel_row_of_y_mm(d, y_mm)))};
}

ImageRGBA8 alignment_pattern(const DisplayParams& d, bool use_viewer_distance) {
  if (const auto issues = validate(d); !issues.empty())
    throw std::invalid_argument("alignment pattern: " + to_string(issues.front()));
  ImageRGBA8 img(d.panel_w_px, d.panel_h_px);
  for (std::size_t k = 3; k < img.pixels.size(); k += 4) img.pixels[k] = 255;
  const LensGrid grid(d, use_viewer_distance);
  for (int j = 0; j < d.lens_ny; ++j)
    for (int i = 0; i < d.lens_nx; ++i) {
      const PointMm c = grid.cell_center(i, j);
      const PanelPixel p = pixel_at(d, c.x, c.y);
      if (p.col < 0 || p.row < 0 || p.col >= d.panel_w_px || p.row >= d.panel_h_px) continue;
      const int col = int(p.col), row = int(p.row);
      if (grid.cell(pixel_center_x_mm(d, col), pixel_center_y_mm(d, row)) != LensCell{i, j}) continue;
      std::memset(img.at(col, row), 255, 4);
    }
  return img;
}

}  // namespace lippmann::render
