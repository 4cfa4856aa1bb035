#pragma once
// Comparing a GPU frame with the CPU reference, and the bound on where they
// may differ by more than a few levels (docs/gpu.md, "Agreement with the CPU"):
// only pixels one of whose sub-rays lands, in the CPU's double arithmetic,
// within kEdgeTolRel * (magnitudes involved) of a layer's rectangle edge. There
// float and double may disagree on whether the ray hits the layer at all.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "render/cpu_renderer.h"
#include "render/image.h"

namespace lippmann::test {

inline constexpr int kMaxLevels = 2;         // allowed channel difference off the edges
inline constexpr double kMinPsnrDb = 40.0;   // issue 4
inline constexpr double kEdgeTolRel = 1e-6;  // about 8 float ulps of the sum of the magnitudes

struct Agreement {
  double psnr_db = 0;        // over all pixels
  double psnr_inner_db = 0;  // with the allowed edge pixels taken from the CPU frame
  int max_diff = 0;          // over all pixels
  int max_diff_inner = 0;    // over pixels off every layer edge
  long long over = 0;        // pixels differing by more than kMaxLevels
  long long over_edge = 0;   // ... of which on a layer edge (allowed)
  std::string first_bad;     // a pixel over the bound and off the edges, if any

  bool ok() const { return psnr_inner_db >= kMinPsnrDb && over == over_edge; }
};

/// True when a sub-ray of pixel (col, row) meets some layer's rectangle edge
/// within the tolerance, with the CPU renderer's geometry and layer positions.
inline bool on_layer_edge(const render::CpuRenderer& cpu, int col, int row) {
  const render::RayGeometry& g = cpu.geometry();
  const int n = g.supersample;
  auto near = [](double pos, double edge, double extra) {
    return std::abs(pos - edge) <= kEdgeTolRel * (std::abs(pos) + std::abs(edge) + extra);
  };
  if (g.rotated) {  // a rotated grid: the ray of sub-sample (kc, kr) through the pixel's lens centre
    const render::RotatedGeometry& r = *g.rotated;
    const int lens = r.lens[std::size_t(row) * std::size_t(g.width) + std::size_t(col)];
    if (lens < 0) return false;
    const render::PointMm c = r.centers[std::size_t(lens)];
    for (int li = 0; li < cpu.layer_count(); ++li) {
      const render::Layer& l = cpu.layer(li);
      const double left = l.center_x_mm - 0.5 * l.width_mm, right = left + l.width_mm;
      const double top = l.center_y_mm + 0.5 * l.height_mm, bottom = top - l.height_mm;
      for (int s = 0; s < n; ++s) {
        const double sx =
            (c.x - r.sample_x[std::size_t(col) * std::size_t(n) + std::size_t(s)]) / r.gap_mm * l.depth_mm;
        const double sy =
            (c.y - r.sample_y[std::size_t(row) * std::size_t(n) + std::size_t(s)]) / r.gap_mm * l.depth_mm;
        const double ex = std::abs(c.x) + std::abs(sx) + l.width_mm, ey = std::abs(c.y) + std::abs(sy) + l.height_mm;
        if (near(c.x + sx, left, ex) || near(c.x + sx, right, ex) || near(c.y + sy, top, ey) ||
            near(c.y + sy, bottom, ey))
          return true;
      }
    }
    return false;
  }
  for (int li = 0; li < cpu.layer_count(); ++li) {
    const render::Layer& l = cpu.layer(li);
    const double left = l.center_x_mm - 0.5 * l.width_mm, right = left + l.width_mm;
    const double top = l.center_y_mm + 0.5 * l.height_mm, bottom = top - l.height_mm;
    for (int s = 0; s < n; ++s) {
      const int kc = col * n + s, kr = row * n + s;
      if (g.cols.valid(kc)) {
        const double lens = g.cols.lens_mm[kc], sz = g.cols.slope[kc] * l.depth_mm;
        const double extra = std::abs(lens) + std::abs(sz) + l.width_mm;
        if (near(lens + sz, left, extra) || near(lens + sz, right, extra)) return true;
      }
      if (g.rows.valid(kr)) {
        const double lens = g.rows.lens_mm[kr], sz = g.rows.slope[kr] * l.depth_mm;
        const double extra = std::abs(lens) + std::abs(sz) + l.height_mm;
        if (near(lens + sz, top, extra) || near(lens + sz, bottom, extra)) return true;
      }
    }
  }
  return false;
}

/// `gpu` against `ref` (the CPU renderer's frame, or the reference renderer's
/// image of the same scene), with the CPU renderer's geometry for the edge test.
inline Agreement compare(const render::CpuRenderer& cpu, const render::ImageRGBA8& ref, const render::ImageRGBA8& gpu) {
  Agreement a;
  if (ref.width != gpu.width || ref.height != gpu.height) {
    a.first_bad = "size mismatch";
    a.over = 1;
    return a;
  }
  a.psnr_db = render::psnr_rgb(ref, gpu);
  render::ImageRGBA8 inner = gpu;
  for (int r = 0; r < ref.height; ++r) {
    for (int c = 0; c < ref.width; ++c) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(ref.at(c, r)[k]) - int(gpu.at(c, r)[k])));
      if (gpu.at(c, r)[3] != 255) d = std::max(d, 256);  // the panel gets opaque pixels
      a.max_diff = std::max(a.max_diff, d);
      const bool edge = d > kMaxLevels && on_layer_edge(cpu, c, r);
      if (!edge) a.max_diff_inner = std::max(a.max_diff_inner, d);
      if (d <= kMaxLevels) continue;
      ++a.over;
      if (edge) {
        ++a.over_edge;
        std::copy(ref.at(c, r), ref.at(c, r) + 4, inner.at(c, r));
      } else if (a.first_bad.empty())
        a.first_bad = "pixel (" + std::to_string(c) + ", " + std::to_string(r) + ") differs by " + std::to_string(d);
    }
  }
  a.psnr_inner_db = render::psnr_rgb(ref, inner);
  return a;
}

inline Agreement compare(const render::CpuRenderer& cpu, const render::ImageRGBA8& gpu) {
  return compare(cpu, cpu.frame(), gpu);
}

/// A layer image with sharp edges (a checker of `cell` texels) and, when
/// `alpha`, a translucent disc of alpha `disc_alpha`: what the GPU tests draw.
inline std::shared_ptr<const render::ImageRGBA8> edge_pattern(int w, int h, bool alpha, int seed, int cell,
                                                              std::uint8_t disc_alpha) {
  auto im = std::make_shared<render::ImageRGBA8>(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      std::uint8_t* p = im->at(c, r);
      p[0] = std::uint8_t((c * 255) / std::max(1, w - 1));
      p[1] = std::uint8_t(((c / cell + r / cell + seed) % 2) ? 230 : 20);
      p[2] = std::uint8_t((r * 255) / std::max(1, h - 1));
      const int dx = c - w / 2, dy = r - h / 2;
      p[3] = alpha && dx * dx + dy * dy < (w * w) / 16 ? disc_alpha : std::uint8_t(255);
    }
  return im;
}

inline std::string describe(const Agreement& a) {
  char buf[256];
  // A message: were first_bad ever that long, it would only be cut short.
  static_cast<void>(std::snprintf(
      buf, sizeof buf,
      "PSNR %.2f dB (%.2f dB off edges), max diff %d (off edges %d), %lld pixels over %d levels, %lld of them "
      "on a layer edge%s%s",
      a.psnr_db, a.psnr_inner_db, a.max_diff, a.max_diff_inner, a.over, kMaxLevels, a.over_edge,
      a.first_bad.empty() ? "" : "; first bad: ", a.first_bad.c_str()));
  return buf;
}

}  // namespace lippmann::test
