#pragma once
// Synthetic chessboard views of a known rig, to test stereo calibration
// without a camera.

#include "common/image.h"
#include "synth/vision_types.h"
#include "vision/rig.h"

namespace lippmann::synth {

/// A planar board: its top-left outer corner and two orthonormal in-plane axes
/// (along the rows of squares, and down the columns), rig frame.
struct BoardPose {
  Vec3 origin_mm;
  Vec3 axis_u{1, 0, 0};
  Vec3 axis_v{0, 0, -1};
};

/// Board of (inner_cols + 1) x (inner_rows + 1) squares with a one-square white
/// margin, seen by one camera, anti-aliased with supersample^2 rays per pixel.
/// The inner corner (i, j) lies at origin + (i + 2) s axis_u + (j + 2) s axis_v
/// (one margin square plus one board square).
BgrImage render_chessboard(const Rig& rig, int camera, const BoardPose& pose, int inner_cols, int inner_rows,
                           double square_mm, int supersample = 3);

}  // namespace lippmann::synth
