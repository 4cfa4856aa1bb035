#include "vision/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lippmann::vision {

namespace {

bool inside_image(const Rig& rig, std::optional<Vec2> px, double margin_px) {
  return px && px->x >= margin_px && px->y >= margin_px && px->x <= rig.width_px - 1 - margin_px &&
         px->y <= rig.height_px - 1 - margin_px;
}

bool all_finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

InteractionVolume default_volume(const Rig& rig, double near_mm, double far_mm) {
  // Sample the slab near..far on a grid wide enough for any webcam's field of
  // view (+-2 depths sideways) and keep the points both cameras see.
  constexpr int kSteps = 48;
  const double reach = 2 * far_mm;
  const double big = std::numeric_limits<double>::max();
  Vec3 lo{big, big, big}, hi{-big, -big, -big};
  for (int iy = 0; iy <= 8; ++iy) {
    const double y = near_mm + (far_mm - near_mm) * iy / 8.0;
    for (int ix = 0; ix <= kSteps; ++ix)
      for (int iz = 0; iz <= kSteps; ++iz) {
        const Vec3 p{rig.baseline_mm / 2 - reach + 2 * reach * ix / kSteps, y, -reach + 2 * reach * iz / kSteps};
        if (!inside_image(rig, project(rig, 0, p), 0) || !inside_image(rig, project(rig, 1, p), 0)) continue;
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
  }
  if (lo.x > hi.x) return {{0, near_mm, 0}, {0, far_mm, 0}};  // the cameras share no view: an empty box
  // One grid step of slack, so that the box bounds the seen region rather
  // than the grid's samples of it.
  const double step = 2 * reach / kSteps;
  return {{lo.x - step, near_mm, lo.z - step}, {hi.x + step, far_mm, hi.z + step}};
}

std::string volume_problem(const InteractionVolume& v) {
  if (!all_finite(v.min_mm) || !all_finite(v.max_mm)) return "not finite";
  if (v.min_mm.x >= v.max_mm.x || v.min_mm.y >= v.max_mm.y || v.min_mm.z >= v.max_mm.z)
    return "empty (each min must be below its max)";
  if (v.max_mm.y <= 0) return "behind the cameras (Y must be positive)";
  return "";
}

bool in_volume(const Rig& rig, const InteractionVolume& v, Vec3 p, double margin_px) {
  if (!all_finite(p)) return false;
  if (p.x < v.min_mm.x || p.x > v.max_mm.x || p.y < v.min_mm.y || p.y > v.max_mm.y || p.z < v.min_mm.z ||
      p.z > v.max_mm.z)
    return false;
  return inside_image(rig, project(rig, 0, p), margin_px) && inside_image(rig, project(rig, 1, p), margin_px);
}

PixelRect volume_window(const Rig& rig, int camera, const InteractionVolume& v) {
  const PixelRect whole{0, 0, rig.width_px, rig.height_px};
  if (!volume_problem(v).empty()) return whole;
  // The box's projection: its corners and edge midpoints (with distortion an
  // edge bows; a 5 x 5 x 5 lattice of the box bounds it closely enough).
  double x0 = rig.width_px, y0 = rig.height_px, x1 = -1, y1 = -1;
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; j <= 4; ++j)
      for (int k = 0; k <= 4; ++k) {
        const Vec3 p{v.min_mm.x + (v.max_mm.x - v.min_mm.x) * i / 4.0, v.min_mm.y + (v.max_mm.y - v.min_mm.y) * j / 4.0,
                     v.min_mm.z + (v.max_mm.z - v.min_mm.z) * k / 4.0};
        const auto px = project(rig, camera, p);
        if (!px) return whole;
        x0 = std::min(x0, px->x);
        y0 = std::min(y0, px->y);
        x1 = std::max(x1, px->x);
        y1 = std::max(y1, px->y);
      }
  PixelRect r{int(std::floor(x0)) - 1, int(std::floor(y0)) - 1, int(std::ceil(x1)) + 2, int(std::ceil(y1)) + 2};
  r.x0 = std::clamp(r.x0, 0, rig.width_px);
  r.y0 = std::clamp(r.y0, 0, rig.height_px);
  r.x1 = std::clamp(r.x1, 0, rig.width_px);
  r.y1 = std::clamp(r.y1, 0, rig.height_px);
  return r;
}

}  // namespace lippmann::vision
