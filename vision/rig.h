#pragma once
// The stereo rig: the paper's convergent model and OpenCV's calibrated model,
// with projection and back-projection in the rig frame of docs/geometry.md,
// "Stereo rig frame" (origin camera 1, X toward camera 2, Y forward, Z up;
// millimetres). Image pixel (col, row), row 0 at the top, centres at integer
// coordinates.

#include <array>
#include <optional>

#include "vision/geometry.h"

namespace lippmann::vision {

/// One camera's intrinsics in OpenCV's model (distortion k1, k2, p1, p2, k3).
struct CameraIntrinsics {
  double fx_px = 554, fy_px = 554;
  double cx_px = 319.5, cy_px = 239.5;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};
};

struct Rig {
  enum class Model { convergent, calibrated };
  Model model = Model::convergent;
  int width_px = 640, height_px = 480;

  // convergent (the paper): identical pinhole cameras, no distortion.
  double baseline_mm = 100;
  double focal_px = 554;
  double cx_px = 319.5, cy_px = 239.5;
  double theta1_rad = deg_to_rad(5), theta2_rad = deg_to_rad(5);  ///< positive = toward each other

  // calibrated (OpenCV stereoCalibrate): x_cam2 = rotation * x_cam1 + translation_mm,
  // camera coordinates x right, y down, z forward.
  std::array<CameraIntrinsics, 2> camera{};
  Mat3 rotation;
  Vec3 translation_mm{-100, 0, 0};
};

/// Where a camera is and how it looks, in the rig frame.
struct CameraPose {
  Vec3 center_mm;
  Mat3 world_to_camera;  ///< rows: camera right, down, forward (OpenCV axes) in rig coordinates
  CameraIntrinsics intrinsics;
};

/// Pose of camera 0 (left) or 1 (right). For the calibrated model the rig frame
/// is built from the calibration: X along the baseline, Z camera 1's up made
/// orthogonal to X, Y = Z x X; for a convergent rig it is the frame of
/// docs/geometry.md.
CameraPose camera_pose(const Rig& rig, int camera);

/// The calibrated description of a convergent rig (same geometry, zero
/// distortion unless given), used to cross-check the two models and to render
/// lens distortion.
Rig to_calibrated(const Rig& convergent, const std::array<double, 5>& distortion = {0, 0, 0, 0, 0});

/// OpenCV's distortion of normalised coordinates.
Vec2 distort_normalized(const CameraIntrinsics& k, Vec2 undistorted);
/// Its inverse by fixed-point iteration; nothing when it does not converge.
std::optional<Vec2> undistort_normalized(const CameraIntrinsics& k, Vec2 distorted);

/// Pixel of a rig-frame point in one camera, or nothing when it is not in front
/// of the camera (the pixel may lie outside the image).
std::optional<Vec2> project(const Rig& rig, int camera, Vec3 point_mm);
std::optional<Vec2> project(const CameraPose& pose, Vec3 point_mm);

/// Ray of a pixel: origin at the camera centre, direction in the rig frame with
/// unit forward component (so the ray parameter is the depth along the optical axis).
struct Ray {
  Vec3 origin_mm;
  Vec3 direction;
};
std::optional<Ray> pixel_ray(const CameraPose& pose, Vec2 px);

}  // namespace lippmann::vision
