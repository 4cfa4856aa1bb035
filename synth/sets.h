#pragma once
// Reproducible synthetic test sequences: the same (set, path, frames, seed)
// always gives the same poses and effects, so `lippmann synth` writes exactly
// the data the accuracy tests use.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vision/rig.h"
#include "synth/hand.h"
#include "synth/vision_types.h"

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
  HandPose pose;
  SynthEffects effects;
};

/// frames poses and effects for the set; every hand stays inside both images
/// (only the arm may leave them).
std::vector<SynthSample> synth_sequence(const Rig& rig, SynthSet set, SynthPath path, int frames,
                                        std::uint32_t seed);

}  // namespace lippmann::synth
