#pragma once
// The explicit rig-to-display transform (docs/geometry.md, "Rig to
// display"): p_display = rotation * p_rig + translation_mm. It is what the
// calibration fits and persists; neither the tracker nor the renderer knows it.

#include <string>
#include <vector>

#include "vision/geometry.h"

namespace lippmann::calibration {

struct RigToDisplay {
  vision::Mat3 rotation;
  vision::Vec3 translation_mm;

  vision::Vec3 apply(vision::Vec3 rig_mm) const { return rotation * rig_mm + translation_mm; }
  /// display -> rig
  vision::Vec3 inverse(vision::Vec3 display_mm) const {
    return vision::transpose(rotation) * (display_mm - translation_mm);
  }
};

/// The uncalibrated mounting: the rig's cameras face the display from the
/// viewer's side, 468 mm in front of the array, the baseline's midpoint above
/// the array's centre, so the seed's hand at rig (50, 450, 40) is at the boat's
/// home (0, 0, 18) in display coordinates. Rig X -> display x, rig Z (up) ->
/// display y, rig Y (forward, toward the display) -> display -z.
RigToDisplay default_rig_to_display();

/// Rotation about the display's x, y, z axes (applied in that order), in degrees.
vision::Mat3 rotation_from_degrees(double rx_deg, double ry_deg, double rz_deg);

/// Angle of the rotation a^T b, in degrees (0 = the same rotation).
double rotation_angle_deg(const vision::Mat3& a, const vision::Mat3& b);

/// Problems that make a matrix unusable as a rotation: not finite, not
/// orthonormal within tolerance, or a reflection. Empty = a rotation.
std::string rotation_problem(const vision::Mat3& r, double tolerance = 1e-6);

enum class FitStatus { ok, too_few_points, degenerate, scale_mismatch, poor_fit, not_finite };
std::string to_string(FitStatus s);

struct FitResult {
  FitStatus status = FitStatus::too_few_points;
  RigToDisplay transform;  ///< set only when status == ok
  double rms_mm = 0;       ///< residual of the rigid (scale 1) fit
  double max_error_mm = 0;
  double scale = 1;      ///< Umeyama's similarity scale, for the scale check
  double spread_mm = 0;  ///< the smallest standard deviation of the points along any axis
  std::string message;   ///< why the fit was refused, or what it achieved
};

struct FitLimits {
  double max_rms_mm = 4.0;        ///< residual above this: poor fit
  double scale_tolerance = 0.05;  ///< |scale - 1| above this: the rig model is wrong
  double min_spread_mm = 5.0;     ///< points closer to a plane or line than this: degenerate
};

/// Fits rotation + translation mapping rig_mm[i] to display_mm[i] (Kabsch /
/// Umeyama through the SVD of the cross-covariance, reflection excluded) and
/// checks it: at least 4 points, spread in all three directions, scale within
/// tolerance of 1, residual within limits. A refused fit carries no transform.
FitResult fit_rig_to_display(const std::vector<vision::Vec3>& rig_mm, const std::vector<vision::Vec3>& display_mm,
                             const FitLimits& limits);

}  // namespace lippmann::calibration
