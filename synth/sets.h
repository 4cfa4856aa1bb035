#pragma once
// Reproducible synthetic test sequences: the same (set, path, frames, seed)
// always gives the same poses and effects, so `lippmann synth` writes exactly
// the data the accuracy tests use.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "synth/hand.h"
#include "synth/vision_types.h"
#include "vision/rig.h"

namespace lippmann::synth {

enum class SynthSet {
  easy,  ///< hand only, fully in view, plain background
  arm,   ///< a forearm crosses the bottom border
  hard,  ///< arm, clutter, skin-coloured distractors, darker skin tones, noise, dim tinted light
};
std::optional<SynthSet> parse_synth_set(const std::string& name);
std::string to_string(SynthSet s);

enum class SynthPath {
  random,  ///< independent poses over the working volume
  sweep,   ///< a left-right sweep with a slow up-down wave
  circle,  ///< a circle in the X-Z plane
};
std::optional<SynthPath> parse_synth_path(const std::string& name);

struct SynthSample {
  HandPose pose;  ///< pose.present == false: a frame without a hand
  SynthEffects effects;
};

/// frames poses and effects for the set; every hand stays inside both images
/// (only the arm may leave them).
std::vector<SynthSample> synth_sequence(const Rig& rig, SynthSet set, SynthPath path, int frames, std::uint32_t seed);

/// A fixed camera in a room: what stays the same over a run (the wall) and
/// when the hand is there. The defaults give synth_sequence's frames.
struct RoomOptions {
  std::shared_ptr<const BgrImage> wall_photo;  ///< SynthEffects::wall_photo (null: a plain wall)
  double wall_photo_width_mm = 2000;
  std::optional<std::array<std::uint8_t, 3>> wall_rgb;  ///< the plain wall's colour (default: the set's)
  int hand_free_frames = 0;           ///< the first frames have no hand (a background can be learned from them)
  bool no_hand = false;               ///< no frame has a hand
  bool person = false;                ///< someone walks behind, across the whole view, over the run
  std::optional<double> noise_sigma;  ///< sensor noise instead of the set's
  /// The cameras are cheap webcams (synth/webcam.h): each frame gets the
  /// model, its frame number and the direction the tip moves in the left
  /// image (the blur's); null = ideal cameras.
  std::shared_ptr<const WebcamModel> camera;
};

/// frames samples: the first hand_free_frames (all of them with no_hand) have
/// no hand; the hand frames after them are exactly synth_sequence(rig, set,
/// path, frames - hand_free_frames, seed), so the path runs over them. Each
/// hand-free frame has the effects of the first hand frame (same wall, light
/// and skin) with a noise seed of its own. The person walks from X = -900 to
/// +1000 mm (left edge to right edge of the seed's views at the wall) over the
/// whole run, hand-free frames included. Reproducible from (set, path, frames,
/// seed, options).
std::vector<SynthSample> synth_sequence(const Rig& rig, SynthSet set, SynthPath path, int frames, std::uint32_t seed,
                                        const RoomOptions& room);

}  // namespace lippmann::synth
