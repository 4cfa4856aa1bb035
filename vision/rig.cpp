#include "vision/rig.h"

#include <cmath>

namespace lippmann::vision {
namespace {

// Rig-frame basis of a calibrated rig expressed in camera-1 coordinates.
Mat3 calibrated_basis(const Rig& rig) {
  const Vec3 c2 = -1.0 * (transpose(rig.rotation) * rig.translation_mm);  // camera 2 centre in camera 1
  const Vec3 x_axis = normalized(c2);
  const Vec3 up{0, -1, 0};
  const Vec3 z_axis = normalized(up - dot(up, x_axis) * x_axis);
  const Vec3 y_axis = cross(z_axis, x_axis);
  return from_rows(x_axis, y_axis, z_axis);
}

}  // namespace

CameraPose camera_pose(const Rig& rig, int camera) {
  CameraPose pose;
  if (rig.model == Rig::Model::convergent) {
    const double t = camera == 0 ? rig.theta1_rad : rig.theta2_rad;
    const double s = camera == 0 ? -std::sin(t) : std::sin(t);
    const Vec3 right{std::cos(t), s, 0};
    const Vec3 forward{camera == 0 ? std::sin(t) : -std::sin(t), std::cos(t), 0};
    pose.center_mm = camera == 0 ? Vec3{0, 0, 0} : Vec3{rig.baseline_mm, 0, 0};
    pose.world_to_camera = from_rows(right, Vec3{0, 0, -1}, forward);
    pose.intrinsics = {rig.focal_px, rig.focal_px, rig.cx_px, rig.cy_px, {0, 0, 0, 0, 0}};
    return pose;
  }
  const Mat3 basis = calibrated_basis(rig);  // rig = basis * cam1
  const Mat3 cam1_from_rig = transpose(basis);
  if (camera == 0) {
    pose.center_mm = {0, 0, 0};
    pose.world_to_camera = cam1_from_rig;
  } else {
    pose.world_to_camera = rig.rotation * cam1_from_rig;
    pose.center_mm = -1.0 * (transpose(pose.world_to_camera) * rig.translation_mm);
  }
  pose.intrinsics = rig.camera[std::size_t(camera)];
  return pose;
}

Rig to_calibrated(const Rig& conv, const std::array<double, 5>& distortion) {
  Rig out = conv;
  out.model = Rig::Model::calibrated;
  const CameraPose p0 = camera_pose(conv, 0), p1 = camera_pose(conv, 1);
  for (int c = 0; c < 2; ++c)
    out.camera[std::size_t(c)] = {conv.focal_px, conv.focal_px, conv.cx_px, conv.cy_px, distortion};
  // x2 = R2 (X - C2) = R2 R1^T x1 - R2 C2
  out.rotation = p1.world_to_camera * transpose(p0.world_to_camera);
  out.translation_mm = -1.0 * (p1.world_to_camera * p1.center_mm);
  return out;
}

Vec2 distort_normalized(const CameraIntrinsics& k, Vec2 u) {
  const auto& d = k.distortion;
  const double r2 = u.x * u.x + u.y * u.y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {u.x * radial + 2 * d[2] * u.x * u.y + d[3] * (r2 + 2 * u.x * u.x),
          u.y * radial + d[2] * (r2 + 2 * u.y * u.y) + 2 * d[3] * u.x * u.y};
}

std::optional<Vec2> undistort_normalized(const CameraIntrinsics& k, Vec2 dist) {
  const auto& d = k.distortion;
  if (d[0] == 0 && d[1] == 0 && d[2] == 0 && d[3] == 0 && d[4] == 0) return dist;
  Vec2 u = dist;
  for (int it = 0; it < 100; ++it) {
    const double r2 = u.x * u.x + u.y * u.y;
    const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
    if (!(radial > 1e-6)) return std::nullopt;
    const double tx = 2 * d[2] * u.x * u.y + d[3] * (r2 + 2 * u.x * u.x);
    const double ty = d[2] * (r2 + 2 * u.y * u.y) + 2 * d[3] * u.x * u.y;
    const Vec2 next{(dist.x - tx) / radial, (dist.y - ty) / radial};
    const double change = norm(next - u);
    u = next;
    if (change < 1e-14) break;
  }
  const Vec2 back = distort_normalized(k, u);
  if (!(norm(back - dist) < 1e-9)) return std::nullopt;
  return u;
}

std::optional<Vec2> project(const CameraPose& pose, Vec3 p) {
  const Vec3 q = pose.world_to_camera * (p - pose.center_mm);
  if (!(q.z > 0) || !finite(q)) return std::nullopt;
  const Vec2 d = distort_normalized(pose.intrinsics, {q.x / q.z, q.y / q.z});
  const Vec2 px{pose.intrinsics.fx_px * d.x + pose.intrinsics.cx_px,
                pose.intrinsics.fy_px * d.y + pose.intrinsics.cy_px};
  if (!std::isfinite(px.x) || !std::isfinite(px.y)) return std::nullopt;
  return px;
}

std::optional<Vec2> project(const Rig& rig, int camera, Vec3 p) {
  return project(camera_pose(rig, camera), p);
}

std::optional<Ray> pixel_ray(const CameraPose& pose, Vec2 px) {
  const CameraIntrinsics& k = pose.intrinsics;
  if (!(k.fx_px != 0 && k.fy_px != 0) || !std::isfinite(px.x) || !std::isfinite(px.y)) return std::nullopt;
  const auto u = undistort_normalized(k, {(px.x - k.cx_px) / k.fx_px, (px.y - k.cy_px) / k.fy_px});
  if (!u) return std::nullopt;
  return Ray{pose.center_mm, transpose(pose.world_to_camera) * Vec3{u->x, u->y, 1.0}};
}

}  // namespace lippmann::vision
