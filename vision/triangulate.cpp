#include "vision/triangulate.h"

#include <algorithm>
#include <cmath>

namespace lippmann::vision {
namespace {

bool finite2(Vec2 p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

// Shared tail of both paths: depths, the gate and the working volume.
Triangulation finish(const Rig& rig, Vec3 point, double depth1, double depth2, double miss_mm, double focal_px,
                     const TriangulationLimits& lim) {
  Triangulation t;
  if (!finite(point) || !std::isfinite(depth1) || !std::isfinite(depth2) || !std::isfinite(miss_mm)) {
    // Only reachable for astronomically far intersections: outside any volume.
    t.status = TriangulationStatus::outside_volume;
    return t;
  }
  t.depth1_mm = depth1;
  t.depth2_mm = depth2;
  if (!(depth1 > 0) || !(depth2 > 0)) {
    t.status = TriangulationStatus::behind_camera;
    return t;
  }
  const double err = miss_mm * focal_px / std::min(depth1, depth2);
  t.epipolar_error_px = std::isfinite(err) ? err : 0.0;
  if (!std::isfinite(err) || err > lim.gate_px) {
    t.status = TriangulationStatus::epipolar_mismatch;
    return t;
  }
  const double half_baseline =
      rig.model == Rig::Model::convergent ? rig.baseline_mm / 2 : 0.5 * norm(rig.translation_mm);
  if (point.y < lim.min_depth_mm || point.y > lim.max_depth_mm ||
      std::abs(point.x - half_baseline) > lim.max_lateral_mm || std::abs(point.z) > lim.max_lateral_mm) {
    t.status = TriangulationStatus::outside_volume;
    return t;
  }
  t.status = TriangulationStatus::ok;
  t.point_mm = point;
  return t;
}

}  // namespace

std::string to_string(TriangulationStatus s) {
  switch (s) {
    case TriangulationStatus::ok:
      return "ok";
    case TriangulationStatus::invalid_input:
      return "invalid_input";
    case TriangulationStatus::parallel_rays:
      return "parallel_rays";
    case TriangulationStatus::behind_camera:
      return "behind_camera";
    case TriangulationStatus::epipolar_mismatch:
      return "epipolar_mismatch";
    case TriangulationStatus::outside_volume:
      return "outside_volume";
  }
  return "invalid_input";
}

Triangulation triangulate_convergent(const Rig& rig, Vec2 left_px, Vec2 right_px, const TriangulationLimits& lim) {
  Triangulation t;
  if (!finite2(left_px) || !finite2(right_px) || rig.model != Rig::Model::convergent) return t;
  const double f = rig.focal_px, b = rig.baseline_mm;
  const double x1 = left_px.x - rig.cx_px, z1 = rig.cy_px - left_px.y;
  const double x2 = right_px.x - rig.cx_px, z2 = rig.cy_px - right_px.y;
  const double c1 = std::cos(rig.theta1_rad), s1 = std::sin(rig.theta1_rad);
  const double c2 = std::cos(rig.theta2_rad), s2 = std::sin(rig.theta2_rad);
  // Ray 1: s * (x1 c1 + f s1, f c1 - x1 s1, z1); ray 2: (b,0,0) + u * (x2 c2 - f s2, x2 s2 + f c2, z2).
  const double a1 = x1 * c1 + f * s1, e1 = f * c1 - x1 * s1;  // ray 1 in the XY plane
  const double a2 = x2 * c2 - f * s2, e2 = x2 * s2 + f * c2;  // ray 2 in the XY plane
  // T = a1 e2 - a2 e1 = f (x1 - x2) cos(t1 + t2) + (x1 x2 + f^2) sin(t1 + t2)
  const double T = a1 * e2 - a2 * e1;
  const double scale = std::hypot(a1, e1) * std::hypot(a2, e2);  // |T| = scale * sin(angle between the rays)
  if (!(std::abs(T) > 1e-12 * scale)) {
    t.status = TriangulationStatus::parallel_rays;
    return t;
  }
  const double s = b * e2 / T;  // ray parameters; depth along each optical axis = parameter * f
  const double u = b * e1 / T;
  const double X = s * a1, Y = s * e1;
  const double Z1 = s * z1, Z2 = u * z2;  // the rays' heights where they cross in the XY plane
  return finish(rig, {X, Y, 0.5 * (Z1 + Z2)}, s * f, u * f, std::abs(Z1 - Z2), f, lim);
}

Triangulation triangulate_rays(const Rig& rig, Vec2 left_px, Vec2 right_px, const TriangulationLimits& lim) {
  Triangulation t;
  if (!finite2(left_px) || !finite2(right_px)) return t;
  const CameraPose p1 = camera_pose(rig, 0), p2 = camera_pose(rig, 1);
  const auto r1 = pixel_ray(p1, left_px), r2 = pixel_ray(p2, right_px);
  if (!r1 || !r2) return t;
  const Vec3 d1 = r1->direction, d2 = r2->direction;
  const Vec3 n = cross(d1, d2);
  const double nn = dot(n, n);
  if (!(nn > 1e-24 * dot(d1, d1) * dot(d2, d2))) {
    t.status = TriangulationStatus::parallel_rays;
    return t;
  }
  // Closest points o1 + s d1 and o2 + u d2: s = ((w x d2) . n) / |n|^2, u = ((w x d1) . n) / |n|^2
  // with w = o2 - o1. No difference of nearly equal products as in the normal equations.
  const Vec3 w = r2->origin_mm - r1->origin_mm;
  const double s = dot(cross(w, d2), n) / nn;
  const double u = dot(cross(w, d1), n) / nn;
  const Vec3 q1 = r1->origin_mm + s * d1, q2 = r2->origin_mm + u * d2;
  const double focal = 0.5 * (p1.intrinsics.fx_px + p2.intrinsics.fx_px);
  // Directions have a unit forward component: s and u are the depths.
  return finish(rig, 0.5 * (q1 + q2), s, u, norm(q1 - q2), focal, lim);
}

Triangulation triangulate(const Rig& rig, Vec2 left_px, Vec2 right_px, const TriangulationLimits& lim) {
  return rig.model == Rig::Model::convergent ? triangulate_convergent(rig, left_px, right_px, lim)
                                             : triangulate_rays(rig, left_px, right_px, lim);
}

}  // namespace lippmann::vision
