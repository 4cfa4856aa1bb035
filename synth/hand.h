#pragma once
// Synthetic stereo rig: a 3D pointing hand (palm, capsule fingers, an extended
// index finger, optionally an arm) ray-traced into both cameras of a rig, with
// the exact fingertip as ground truth. Only the camera effects a scene
// declares are computed. The appliance's simulated cameras use it too:
//
//   synth::HandPose pose;  pose.tip_mm = {50, 450, 40};  pose.direction = {0, 0, 1};
//   synth::SynthEffects fx;  fx.noise_sigma = 3;
//   const synth::StereoFrame f = synth::render_stereo(rig, pose, fx);
//   // f.image[0], f.image[1]: BGR frames; f.tip_mm, f.tip_px[c]: ground truth; f.rig: the
//   // rig that describes the images (calibrated with distortion when fx.distortion is set).

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/parallel.h"
#include "vision/geometry.h"
#include "vision/image.h"
#include "vision/rig.h"
#include "synth/vision_types.h"

namespace lippmann::synth {

/// A pointing hand: the index fingertip (its most distal surface point) and
/// the direction the finger points, both in the rig frame.
struct HandPose {
  Vec3 tip_mm{50, 450, 40};
  Vec3 direction{0, 0, 1};
  Vec3 palm_facing{0, -1, 0};  ///< the side the palm faces (made orthogonal to direction)
  bool arm = false;            ///< a forearm from the wrist (long enough to cross an image border)
  Vec3 arm_direction{0, 0, 0};  ///< from the wrist toward the elbow; zero = opposite the finger
  double arm_length_mm = 500;
  double finger_radius_mm = 8;
  bool thumb_out = true;  ///< the thumb sticks out sideways: a second candidate extremity
};

struct Capsule {
  Vec3 a_mm, b_mm;
  double radius_mm = 0;
};

/// The hand's capsules; the first is the index finger, whose far cap ends at tip_mm.
std::vector<Capsule> hand_capsules(const HandPose& pose);

/// Camera effects; each is computed only when it differs from the default.
struct SynthEffects {
  std::array<std::uint8_t, 3> skin_rgb{224, 172, 140};
  std::array<std::uint8_t, 3> background_rgb{70, 90, 110};
  double wall_depth_mm = 1500;  ///< background wall (plane Y = this)
  double noise_sigma = 0;       ///< Gaussian sensor noise, 8-bit levels per channel
  double light_level = 1;       ///< overall exposure
  std::array<double, 3> light_rgb{1, 1, 1};  ///< light colour (R, G, B gains)
  int clutter_rects = 0;    ///< coloured (non-skin) rectangles on the wall
  int distractors = 0;      ///< skin-coloured balls in the background, away from the hand
  double motion_blur_px = 0;  ///< box blur length along motion_dir
  Vec2 motion_dir{1, 0};
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  ///< OpenCV k1 k2 p1 p2 k3; nonzero renders through it
  std::uint32_t layout_seed = 1;  ///< clutter and distractor placement
  std::uint32_t noise_seed = 1;   ///< per frame
  int supersample = 2;            ///< rays per pixel side where the foreground is (anti-aliasing)
};

struct StereoFrame {
  std::array<BgrImage, 2> image;
  Vec3 tip_mm;                              ///< exact 3D fingertip
  std::array<std::optional<Vec2>, 2> tip_px;  ///< its projection in each camera (may lie off-image)
  Rig rig;                                  ///< the rig that describes the images
};

/// Renders the pose seen by both cameras. pf runs rows in parallel (empty = serial).
StereoFrame render_stereo(const Rig& rig, const HandPose& pose, const SynthEffects& effects,
                          const common::ParallelFor& pf = {});

/// True when every part of the hand but the arm projects inside both images,
/// margin_px away from the borders (used to draw poses for the test sets).
bool hand_inside_images(const Rig& rig, const HandPose& pose, double margin_px);

}  // namespace lippmann::synth
