#pragma once
// Ground truth per pixel for the skin tests and the skin benchmark: the same
// pose rendered (without noise) over a black and over a white wall. Pixels of
// the same colour in both are certainly hand; pixels black over the black
// wall and lit over the white one are certainly wall; edge pixels, which mix
// the two, are neither.

#include <array>
#include <cstdint>
#include <vector>

#include "synth/hand.h"

namespace lippmann::vision::test {

struct HandTruth {
  synth::StereoFrame frame;                       ///< with the effects as given (noise included)
  std::array<std::vector<std::uint8_t>, 2> hand;  ///< per camera, 1 = certainly hand
  std::array<std::vector<std::uint8_t>, 2> wall;  ///< per camera, 1 = certainly wall
};

inline HandTruth render_with_truth(const Rig& rig, const synth::HandPose& pose, synth::SynthEffects fx) {
  HandTruth t;
  t.frame = synth::render_stereo(rig, pose, fx);
  fx.noise_sigma = 0;
  fx.background_rgb = {0, 0, 0};
  const synth::StereoFrame black = synth::render_stereo(rig, pose, fx);
  fx.background_rgb = {255, 255, 255};
  const synth::StereoFrame white = synth::render_stereo(rig, pose, fx);
  for (std::size_t c = 0; c < 2; ++c) {
    const auto &a = black.image[c].pixels, &b = white.image[c].pixels;
    t.hand[c].resize(a.size() / 3);
    t.wall[c].resize(a.size() / 3);
    for (std::size_t i = 0; i < t.hand[c].size(); ++i) {
      const std::uint8_t* p = &a[3 * i];
      const std::uint8_t* q = &b[3 * i];
      t.hand[c][i] = p[0] == q[0] && p[1] == q[1] && p[2] == q[2];
      t.wall[c][i] = p[0] == 0 && p[1] == 0 && p[2] == 0 && q[0] > 0 && q[1] > 0 && q[2] > 0;
    }
  }
  return t;
}

}  // namespace lippmann::vision::test
