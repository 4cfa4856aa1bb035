#include "render/reconstruct.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace lippmann::render {
namespace {

// The RGB of the four panel pixels (c0 or c1, r0 or r1) blended with weight
// fu towards c1 and fv towards r1.
void blend_taps(const ImageRGBA8& eia, int c0, int c1, int r0, int r1, double fu, double fv, double rgb[3]) {
  for (int c = 0; c < 3; ++c) {
    const double top = eia.at(c0, r0)[c] + (eia.at(c1, r0)[c] - eia.at(c0, r0)[c]) * fu;
    const double bot = eia.at(c0, r1)[c] + (eia.at(c1, r1)[c] - eia.at(c0, r1)[c]) * fu;
    rgb[c] = top + (bot - top) * fv;
  }
}

// Bilinear panel sample at fractional pixel coordinates (col, row) measured
// from the top-left corner of the panel; false outside the panel.
bool sample_panel(const ImageRGBA8& eia, double col, double row, double rgb[3]) {
  const double u = col - 0.5, v = row - 0.5;
  if (!(u >= -0.5 && v >= -0.5 && u <= eia.width - 0.5 && v <= eia.height - 0.5)) return false;
  const int i = int(std::floor(u)), j = int(std::floor(v));
  const double fu = u - i, fv = v - j;
  const int i0 = std::clamp(i, 0, eia.width - 1), i1 = std::clamp(i + 1, 0, eia.width - 1);
  const int j0 = std::clamp(j, 0, eia.height - 1), j1 = std::clamp(j + 1, 0, eia.height - 1);
  blend_taps(eia, i0, i1, j0, j1, fu, fv, rgb);
  return true;
}

// A neighbour sees the point a pixel's ray reaches at depth z for a fraction
// 1 - g / |z| of the pixels; below this fraction no depth is reported.
constexpr double kMinCoverage = 0.25;

// As sample_panel, but only from pixels of lens (i, j): a tap on a pixel of
// another lens gets no weight (the others' weights renormalised; equal
// weights when all the in-lens taps had weight 0), so that an elemental image
// is never blended with its neighbour's.
bool sample_lens(const ImageRGBA8& eia, const DisplayParams& d, const LensGrid& grid, double col, double row, int i,
                 int j, double rgb[3]) {
  const double u = col - 0.5, v = row - 0.5;
  const int c0 = int(std::floor(u)), r0 = int(std::floor(v));
  const double fu = u - c0, fv = v - r0;
  double w[4] = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
  const int cs[4] = {c0, c0 + 1, c0, c0 + 1}, rs[4] = {r0, r0, r0 + 1, r0 + 1};
  bool in[4];
  int n_in = 0;
  double total = 0.0;
  for (int k = 0; k < 4; ++k) {
    in[k] = cs[k] >= 0 && cs[k] < eia.width && rs[k] >= 0 && rs[k] < eia.height &&
            grid.cell(pixel_center_x_mm(d, cs[k]), pixel_center_y_mm(d, rs[k])) == LensCell{i, j};
    n_in += in[k];
    total += in[k] ? w[k] : 0.0;
  }
  if (n_in == 0) return false;
  for (int k = 0; k < 4; ++k) w[k] = !in[k] ? 0.0 : total > 0.0 ? w[k] / total : 1.0 / n_in;
  for (int c = 0; c < 3; ++c) {
    rgb[c] = 0.0;
    for (int k = 0; k < 4; ++k)
      if (in[k]) rgb[c] += w[k] * eia.at(cs[k], rs[k])[c];
  }
  return true;
}

void check_sizes(const ImageRGBA8& eia, const DisplayParams& d) {
  if (eia.width != d.panel_w_px || eia.height != d.panel_h_px)
    throw std::invalid_argument("EIA is " + std::to_string(eia.width) + "x" + std::to_string(eia.height) +
                                " but the display panel is " + std::to_string(d.panel_w_px) + "x" +
                                std::to_string(d.panel_h_px));
}

// Calls fn(col, row, i, j, x, y) for every panel pixel inside the lens array,
// with its lens (i, j) (the grid rotated as registered) and where its display
// ray is at depth z.
template <class Fn>
void for_each_ray(const ImageRGBA8& eia, const DisplayParams& d, double z, bool vd, Fn&& fn) {
  const LensGrid grid(d, vd);
  for (int row = 0; row < eia.height; ++row) {
    const double yp = pixel_center_y_mm(d, row);
    for (int col = 0; col < eia.width; ++col) {
      const double xp = pixel_center_x_mm(d, col);
      const LensCell cell = grid.cell(xp, yp);
      if (!cell.valid()) continue;
      const PointMm c = grid.center(cell.i, cell.j);
      fn(col, row, cell.i, cell.j, c.x + (c.x - xp) / d.gap_mm * z, c.y + (c.y - yp) / d.gap_mm * z);
    }
  }
}

}  // namespace

PlaneGrid array_grid(const DisplayParams& d, double pitch_mm, double margin_mm) {
  if (!(pitch_mm > 0.0) || !std::isfinite(pitch_mm))
    throw std::invalid_argument("plane pitch must be a positive finite number");
  PlaneGrid g;
  // The (rotated) array's bounding box.
  const LensGrid lenses(d, false);
  const double aw = d.lens_nx * lens_pitch_x_mm(d), ah = d.lens_ny * lens_pitch_y_mm(d);
  const double c = std::abs(lenses.cos_theta()), sn = std::abs(lenses.sin_theta());
  const double w = aw * c + ah * sn + 2 * margin_mm;
  const double h = aw * sn + ah * c + 2 * margin_mm;
  g.pitch_mm = pitch_mm;
  g.width = std::max(1, int(std::ceil(w / pitch_mm)));
  g.height = std::max(1, int(std::ceil(h / pitch_mm)));
  if (double(g.width) * g.height > 64.0e6)
    throw std::invalid_argument("plane grid would exceed 64 Mpixel; choose a larger pitch");
  g.left_mm = -0.5 * g.width * pitch_mm;
  g.top_mm = 0.5 * g.height * pitch_mm;
  return g;
}

ImageRGBA8 reconstruct_plane(const ImageRGBA8& eia, const DisplayParams& d, double z, const PlaneGrid& grid, bool vd) {
  check_sizes(eia, d);
  if (!std::isfinite(z)) throw std::invalid_argument("depth must be finite");
  std::vector<double> sum(std::size_t(grid.width) * grid.height * 4, 0.0);
  for_each_ray(eia, d, z, vd, [&](int col, int row, int, int, double x, double y) {
    const double gu = (x - grid.left_mm) / grid.pitch_mm - 0.5;
    const double gv = (grid.top_mm - y) / grid.pitch_mm - 0.5;
    if (!(gu > -1.0 && gu < grid.width && gv > -1.0 && gv < grid.height)) return;
    const int gi = int(std::floor(gu)), gj = int(std::floor(gv));
    const double fu = gu - gi, fv = gv - gj;
    const std::uint8_t* p = eia.at(col, row);
    for (int dj = 0; dj < 2; ++dj) {
      for (int di = 0; di < 2; ++di) {
        const int ci = gi + di, cj = gj + dj;
        if (ci < 0 || cj < 0 || ci >= grid.width || cj >= grid.height) continue;
        const double w = (di ? fu : 1 - fu) * (dj ? fv : 1 - fv);
        double* s = &sum[(std::size_t(cj) * grid.width + ci) * 4];
        s[0] += w * p[0];
        s[1] += w * p[1];
        s[2] += w * p[2];
        s[3] += w;
      }
    }
  });
  ImageRGBA8 out(grid.width, grid.height);
  for (std::size_t k = 0; k < out.pixels.size(); k += 4) {
    const double w = sum[k + 3];
    for (int c = 0; c < 3; ++c)
      out.pixels[k + c] = w > 1e-9 ? std::uint8_t(std::clamp(sum[k + c] / w + 0.5, 0.0, 255.0)) : 0;
    out.pixels[k + 3] = 255;
  }
  return out;
}

ImageRGBA8 reconstruct_view(const ImageRGBA8& eia, const DisplayParams& d, double ax, double ay, int scale) {
  check_sizes(eia, d);
  if (!std::isfinite(ax) || !std::isfinite(ay) || std::abs(ax) >= M_PI / 2 || std::abs(ay) >= M_PI / 2)
    throw std::invalid_argument("view angles must be finite and within (-90, 90) degrees");
  if (scale < 1 || scale > 64) throw std::invalid_argument("scale must be between 1 and 64");
  const double tx = std::tan(ax), ty = std::tan(ay);
  ImageRGBA8 out(d.lens_nx * scale, d.lens_ny * scale);
  const LensGrid grid(d, false);
  for (int j = 0; j < d.lens_ny; ++j) {
    for (int i = 0; i < d.lens_nx; ++i) {
      // The display ray through lens centre L with direction (tx, ty) per unit
      // z starts on the panel at L - g (tx, ty).
      const PointMm lens = grid.center(i, j);
      const double xp = lens.x - d.gap_mm * tx;
      const double yp = lens.y - d.gap_mm * ty;
      double rgb[3] = {0, 0, 0};
      sample_panel(eia, panel_col_of_x_mm(d, xp), panel_row_of_y_mm(d, yp), rgb);
      for (int sj = 0; sj < scale; ++sj)
        for (int si = 0; si < scale; ++si) {
          std::uint8_t* o = out.at(i * scale + si, j * scale + sj);
          for (int c = 0; c < 3; ++c) o[c] = std::uint8_t(std::clamp(rgb[c] + 0.5, 0.0, 255.0));
          o[3] = 255;
        }
    }
  }
  return out;
}

std::optional<double> elemental_disagreement(const ImageRGBA8& eia, const DisplayParams& d, double z, bool vd) {
  check_sizes(eia, d);
  if (!std::isfinite(z) || z == 0.0) return std::nullopt;
  double sum = 0.0;
  long long count = 0, pixels = 0;
  const double gz = d.gap_mm / z;
  const LensGrid grid(d, vd);
  for_each_ray(eia, d, z, vd, [&](int col, int row, int i, int j, double x, double y) {
    const std::uint8_t* p = eia.at(col, row);
    ++pixels;
    static constexpr int kN[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& nb : kN) {
      const int ni = i + nb[0], nj = j + nb[1];
      if (ni < 0 || nj < 0 || ni >= d.lens_nx || nj >= d.lens_ny) continue;
      // The neighbour's panel point whose ray through its lens centre meets (x, y, z).
      const PointMm nl = grid.center(ni, nj);
      const double nxp = nl.x - (x - nl.x) * gz, nyp = nl.y - (y - nl.y) * gz;
      if (grid.cell(nxp, nyp) != LensCell{ni, nj}) continue;
      double rgb[3];
      if (!sample_lens(eia, d, grid, panel_col_of_x_mm(d, nxp), panel_row_of_y_mm(d, nyp), ni, nj, rgb)) continue;
      for (int c = 0; c < 3; ++c) sum += (rgb[c] - p[c]) * (rgb[c] - p[c]) / 3.0;
      ++count;
    }
  });
  // Near the lens plane (|z| < g / (1 - kMinCoverage)) a point is seen by
  // too few neighbouring lenses for their agreement to mean anything.
  if (count == 0 || double(count) < kMinCoverage * 4.0 * double(pixels)) return std::nullopt;
  return sum / double(count);
}

std::optional<double> depth_of_least_disagreement(const ImageRGBA8& eia, const DisplayParams& d, double z0, double z1,
                                                  double step, bool vd) {
  if (!(step > 0.0) || !std::isfinite(z0) || !std::isfinite(z1) || !(z1 >= z0) || (z1 - z0) / step > 10000.0)
    throw std::invalid_argument("depth scan: need finite z0 <= z1 and step > 0 with at most 10000 steps");
  std::optional<double> best;
  double best_cost = 0.0;
  auto consider = [&](double z) {
    const std::optional<double> c = elemental_disagreement(eia, d, z, vd);
    if (c && (!best || *c < best_cost)) best = z, best_cost = *c;
  };
  const long n = long(std::floor((z1 - z0) / step + 1e-9));
  for (long i = 0; i <= n; ++i) consider(z0 + double(i) * step);
  if (!best) return std::nullopt;
  const double coarse = *best;
  for (int i = -20; i <= 20; ++i) {
    const double z = coarse + i * step / 20.0;
    if (i != 0 && z >= z0 && z <= z1) consider(z);
  }
  return best;
}

}  // namespace lippmann::render
