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
#include <memory>
#include <optional>
#include <vector>

#include "common/image.h"
#include "common/parallel.h"
#include "synth/vision_types.h"
#include "synth/webcam.h"
#include "vision/geometry.h"
#include "vision/rig.h"

namespace lippmann::synth {

/// A pointing hand: the index fingertip (its most distal surface point) and
/// the direction the finger points, both in the rig frame.
struct HandPose {
  Vec3 tip_mm{50, 450, 40};
  Vec3 direction{0, 0, 1};
  Vec3 palm_facing{0, -1, 0};   ///< the side the palm faces (made orthogonal to direction)
  bool arm = false;             ///< a forearm from the wrist (long enough to cross an image border)
  Vec3 arm_direction{0, 0, 0};  ///< from the wrist toward the elbow; zero = opposite the finger
  double arm_length_mm = 500;
  double finger_radius_mm = 8;
  bool thumb_out = true;  ///< the thumb sticks out sideways: a second candidate extremity
  /// false: no hand in the room (the frame is the wall, distractors and person
  /// only). Last, so that positional initialisers written before it still mean the same.
  bool present = true;
};

struct Capsule {
  Vec3 a_mm, b_mm;
  double radius_mm = 0;
};

/// The hand's capsules; the first is the index finger, whose far cap ends at tip_mm.
std::vector<Capsule> hand_capsules(const HandPose& pose);

/// Someone walking past behind the hand, close to the wall: head, torso and
/// arms as capsules, all of them skin-coloured (a bare-armed person in a
/// skin-coloured shirt, the worst case for a colour segmentation). Rig frame.
struct WalkingPerson {
  double x_mm = 0;         ///< the body's axis (it walks along X)
  double depth_mm = 1350;  ///< Y of the body's axis (a wall at 1500 mm: 150 mm in front of it)
  std::array<std::uint8_t, 3> skin_rgb{198, 134, 96};
};

/// The capsules of a walking person (head, neck, torso, two arms).
std::vector<Capsule> person_capsules(const WalkingPerson& person);

/// Camera effects; each is computed only when it differs from the default.
struct SynthEffects {
  std::array<std::uint8_t, 3> skin_rgb{224, 172, 140};
  std::array<std::uint8_t, 3> background_rgb{70, 90, 110};  ///< the wall's colour where no photo is
  double wall_depth_mm = 1500;                              ///< background wall (plane Y = this)
  /// A photograph on the wall (shared: copies of the effects are cheap). It
  /// spans wall_photo_width_mm along X, its height in proportion, centred on
  /// the point of the wall straight ahead of the middle of the baseline (X and
  /// Z of the midpoint of the two camera centres); beyond its edges it repeats
  /// mirrored (no seams: the wall has no edges of its own). Sampled bilinearly
  /// at the wall point a ray hits, so both cameras see one plane. Null = plain wall.
  std::shared_ptr<const BgrImage> wall_photo;
  double wall_photo_width_mm = 2000;         ///< the seed's views at 1.5 m span about 1.7 m x 1.3 m
  std::optional<WalkingPerson> person;       ///< someone walking behind the hand
  double noise_sigma = 0;                    ///< Gaussian sensor noise, 8-bit levels per channel
  double light_level = 1;                    ///< overall exposure
  std::array<double, 3> light_rgb{1, 1, 1};  ///< light colour (R, G, B gains)
  int clutter_rects = 0;                     ///< coloured (non-skin) rectangles on the wall
  int distractors = 0;                       ///< skin-coloured balls in the background, away from the hand
  double motion_blur_px = 0;                 ///< box blur length along motion_dir
  Vec2 motion_dir{1, 0};
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  ///< OpenCV k1 k2 p1 p2 k3; nonzero renders through it
  std::uint32_t layout_seed = 1;                    ///< clutter and distractor placement
  std::uint32_t noise_seed = 1;                     ///< per frame
  int supersample = 2;                              ///< rays per pixel side where the foreground is (anti-aliasing)
  /// Which cameras' images are rendered (left, right). A camera left out
  /// costs nothing: its image stays empty, its tip_px is still given. Two
  /// cameras exposing at different instants render one view each.
  std::array<bool, 2> views{true, true};
  /// The wall alone as these effects draw it (render_wall), shared: pixels
  /// that no object can reach are copied from it instead of traced. It must
  /// come from the same rig and wall effects (background, photo, clutter,
  /// light); null = every pixel traced.
  std::shared_ptr<const std::array<BgrImage, 2>> wall;
  /// A cheap webcam's effects (synth/webcam.h), per camera; null = an ideal
  /// camera (the effects above only). With it motion_blur_px is unused: the
  /// model draws the blur of what moves, along motion_dir.
  std::shared_ptr<const WebcamModel> webcam;
  std::int64_t frame_index = 0;  ///< the frame's number in its sequence (the webcam's time)
};

struct StereoFrame {
  std::array<BgrImage, 2> image;
  bool hand = true;  ///< false: no hand was rendered, tip_mm means nothing
  Vec3 tip_mm;       ///< exact 3D fingertip
  std::array<std::optional<Vec2>, 2>
      tip_px;  ///< its projection in each camera (may lie off-image; none without a hand)
  Rig rig;     ///< the rig that describes the images
  /// A webcam that sends YUYV: the frame as it arrives (image holds its BGR
  /// before the conversion); empty otherwise.
  std::array<common::YuyvImage, 2> yuyv;
  /// What the webcam's wire did to each camera's colour: lossy when `image`
  /// came through its MJPEG, half_width for YUYV, else full.
  std::array<common::ChromaFidelity, 2> chroma{common::ChromaFidelity::full, common::ChromaFidelity::full};
  /// What the tracker gets from camera c: the YUYV frame when there is one,
  /// else the BGR, marked with its chroma.
  common::ImageView view(int c) const {
    const auto i = std::size_t(c);
    return yuyv[i].pixels.empty() ? image[i].view(chroma[i]) : yuyv[i].view();
  }
};

/// Renders the pose seen by both cameras. pf runs rows in parallel (empty = serial).
StereoFrame render_stereo(const Rig& rig, const HandPose& pose, const SynthEffects& effects,
                          const common::ParallelFor& pf = {});

/// Both cameras' views of the wall alone (no hand, no person, no
/// distractors, no noise or blur): what SynthEffects::wall caches for a
/// camera that renders the same room frame after frame.
std::array<BgrImage, 2> render_wall(const Rig& rig, const SynthEffects& effects);

/// The wall's own colour (R, G, B, 0..255, before the light's gain) at the
/// wall point (x_mm, wall_depth_mm, z_mm): the photo's or background_rgb.
std::array<double, 3> wall_rgb_at(const Rig& rig, const SynthEffects& effects, double x_mm, double z_mm);

/// True when every part of the hand but the arm projects inside both images,
/// margin_px away from the borders (used to draw poses for the test sets).
bool hand_inside_images(const Rig& rig, const HandPose& pose, double margin_px);

}  // namespace lippmann::synth
