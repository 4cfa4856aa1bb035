#pragma once
// The daemon's state, derived from facts after every event instead of set
// by hand: degraded is "no cameras, or the panel failed"; calibrating is "a
// calibration session is open"; tracking is "the last pair had a fingertip".

#include <string>

namespace lippmann::daemon {

enum class DaemonState { starting, tracking, idle, calibrating, degraded };
std::string to_string(DaemonState s);

struct StateFacts {
  bool cameras = false;        ///< a stereo source is open
  bool output_failed = false;  ///< the configured panel is missing (frames go to memory)
  bool calibrating = false;    ///< a calibration session is open
  bool presented = false;      ///< at least one frame has been presented
  bool hand = false;           ///< the last pair's fingertip is being followed
};

/// Degraded first (it says what is broken), then calibrating, starting (no
/// frame yet), tracking, idle.
DaemonState derive_state(const StateFacts& f);

}  // namespace lippmann::daemon
