#pragma once
// The tracker as the daemon runs it has a background model that learns the
// room before it reports tips (TrackStatus::learning). Tests that track a
// still pair show it the room first: the same scene rendered without the hand.

#include "synth/hand.h"
#include "vision/tracker.h"

namespace lippmann::test {

/// The room of `effects` (no hand) as the tracker's background; returns that pair.
inline synth::StereoFrame learn_room(vision::StereoTracker& tracker, const synth::SynthEffects& effects = {}) {
  synth::HandPose none;
  none.present = false;
  synth::StereoFrame room = synth::render_stereo(tracker.rig(), none, effects);
  tracker.learn_background(room.image[0].view(), room.image[1].view());
  return room;
}

}  // namespace lippmann::test
