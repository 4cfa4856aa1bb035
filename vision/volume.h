#pragma once
// The interaction volume: where a fingertip is accepted, in the rig frame
// (docs/geometry.md, "Stereo rig frame"). A box, and inside it only the points
// both cameras see. Its projection bounds the search in each image; a tip
// triangulated outside it is outside_volume and never moves anything. A wall,
// a face or a cat behind the user is farther than any arm reaches: the box's
// far face is what tells the room from the hand.

#include <optional>
#include <string>

#include "vision/geometry.h"
#include "vision/image.h"
#include "vision/rig.h"

namespace lippmann::vision {

struct InteractionVolume {
  Vec3 min_mm, max_mm;  ///< rig frame: X along the baseline, Y forward (depth), Z up
  bool operator==(const InteractionVolume&) const = default;
};

/// The default when a rig file has none: the space both cameras see between
/// near_mm and far_mm in front of the baseline (Y), as a box bounding it.
InteractionVolume default_volume(const Rig& rig, double near_mm = 150, double far_mm = 650);

/// Problems that make it unusable (not finite, empty, behind the cameras); empty = fine.
std::string volume_problem(const InteractionVolume& v);

/// Inside the box and in front of both cameras, projecting inside both images
/// (margin_px from their borders).
bool in_volume(const Rig& rig, const InteractionVolume& v, Vec3 p_mm, double margin_px = 0);

/// The image window the volume projects to in `camera` (the bounding rect of
/// its projection, clamped to the image; the whole image when a part of the
/// box is behind the camera).
PixelRect volume_window(const Rig& rig, int camera, const InteractionVolume& v);

}  // namespace lippmann::vision
