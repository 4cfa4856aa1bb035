#pragma once
// Fingertip position from one pixel in each camera. Double precision; every
// answer carries a status and a point only when the status is ok (never NaN or
// infinity). The convergent closed form is derived in docs/vision.md.

#include <optional>
#include <string>

#include "vision/geometry.h"
#include "vision/rig.h"

namespace lippmann::vision {

enum class TriangulationStatus {
  ok,
  invalid_input,      ///< a pixel is not finite, or cannot be undistorted
  parallel_rays,      ///< the two rays do not converge (no finite intersection)
  behind_camera,      ///< they meet behind a camera (e.g. disparity of the wrong sign)
  epipolar_mismatch,  ///< the rays miss each other by more than the gate
  outside_volume,     ///< they meet outside the working volume
};
std::string to_string(TriangulationStatus s);

/// The working volume and the epipolar consistency gate.
struct TriangulationLimits {
  double min_depth_mm = 50;  ///< Y (forward) range of the working volume
  double max_depth_mm = 3000;
  double max_lateral_mm = 2000;  ///< |X - b/2| and |Z| limit
  double gate_px = 8;            ///< largest miss distance between the rays, in pixels of the nearer camera
};

struct Triangulation {
  TriangulationStatus status = TriangulationStatus::invalid_input;
  std::optional<Vec3> point_mm;         ///< rig frame; set only when status == ok
  double epipolar_error_px = 0;         ///< the rays' miss distance in pixels (finite, 0 if unknown)
  double depth1_mm = 0, depth2_mm = 0;  ///< along each optical axis (finite, 0 if unknown)
};

/// The paper's convergent closed form, corrected (docs/vision.md). Pixels are
/// image (col, row); the rig must be the convergent model.
Triangulation triangulate_convergent(const Rig& rig, Vec2 left_px, Vec2 right_px,
                                     const TriangulationLimits& limits = {});

/// General path for any rig (calibrated or convergent): undistort, back-project
/// and take the midpoint of the shortest segment between the two rays, with
/// the cross-product form that stays exact for nearly parallel rays.
Triangulation triangulate_rays(const Rig& rig, Vec2 left_px, Vec2 right_px, const TriangulationLimits& limits = {});

/// The model's own path: closed form for convergent rigs, rays for calibrated.
Triangulation triangulate(const Rig& rig, Vec2 left_px, Vec2 right_px, const TriangulationLimits& limits = {});

}  // namespace lippmann::vision
