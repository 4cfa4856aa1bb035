#pragma once
// The depth at which a reconstructed plane matches a layer's own image best
// (PSNR over a grid aligned with the layer's texels): where a viewer sees the
// layer in focus and in place. Shared by the registration tests and
// tests/bench/registration_eval.cpp.

#include "render/reconstruct.h"

namespace lippmann::test {

struct PlaneMatch {
  double depth_mm = 0.0;
  double psnr_db = 0.0;
};

/// Scans z0 +- range_mm in 0.25 mm steps, then 0.05 mm around the best.
inline PlaneMatch best_plane(const render::ImageRGBA8& eia, const render::DisplayParams& d,
                             const render::ImageRGBA8& layer_image, const render::PlaneGrid& grid, double z0,
                             double range_mm = 3.0) {
  auto psnr_at = [&](double z) { return render::psnr_rgb(render::reconstruct_plane(eia, d, z, grid), layer_image); };
  PlaneMatch best{z0, psnr_at(z0)};
  const int n = int(range_mm / 0.25);
  for (int i = -n; i <= n; ++i) {
    const double p = psnr_at(z0 + 0.25 * i);
    if (p > best.psnr_db) best = {z0 + 0.25 * i, p};
  }
  const double coarse = best.depth_mm;
  for (int i = -5; i <= 5; ++i) {
    const double p = psnr_at(coarse + 0.05 * i);
    if (p > best.psnr_db) best = {coarse + 0.05 * i, p};
  }
  return best;
}

/// A grid of `texels_per_mm` cells a mm over a layer of w x h mm centred on
/// the array: one cell per texel of its image.
inline render::PlaneGrid layer_grid(double w_mm, double h_mm, int texels_per_mm) {
  render::PlaneGrid g;
  g.pitch_mm = 1.0 / texels_per_mm;
  g.left_mm = -0.5 * w_mm;
  g.top_mm = 0.5 * h_mm;
  g.width = int(w_mm * texels_per_mm);
  g.height = int(h_mm * texels_per_mm);
  return g;
}

}  // namespace lippmann::test
