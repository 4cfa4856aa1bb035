#pragma once
// One Euro filter (Casiez, Roussel and Vogel, CHI 2012) for the 3D fingertip:
// a low-pass whose cutoff rises with speed, so a still finger is steady and a
// moving one does not lag. Robust to what a camera loop does to it: repeated
// timestamps, dropped frames (longer steps) and loss/reacquisition of the hand.

#include <optional>

#include "vision/geometry.h"

namespace lippmann::vision {

struct OneEuroParams {
  /// Cutoff at rest: at 30 fps, 1 Hz cuts jitter at rest to about a third (about 1.3 Hz
  /// effective with the jitter speed; one_euro_test measures it).
  double min_cutoff_hz = 1.0;
  /// Cutoff increase per mm/s of speed: at 200 mm/s the cutoff is 1 + 0.02 * 200 = 5 Hz.
  double beta_per_mm = 0.02;
  /// Cutoff of the speed estimate itself.
  double derivative_cutoff_hz = 1.0;
  /// A gap longer than this (hand lost, camera stalled) restarts the filter at
  /// the new sample instead of gliding from a stale position.
  double reset_after_s = 0.5;

  bool operator==(const OneEuroParams&) const = default;
};

class OneEuroFilter3 {
 public:
  explicit OneEuroFilter3(OneEuroParams params = {});

  /// Filters a sample taken at time_s. A timestamp equal to or older than the
  /// last one does not advance time: the previous output is returned unchanged.
  /// Non-finite samples are ignored the same way. The first sample, and the
  /// first after reset() or after a gap > reset_after_s, passes unfiltered.
  Vec3 filter(Vec3 sample_mm, double time_s);

  /// The hand was lost: the next sample starts afresh.
  void reset();

  /// The last output, if any.
  std::optional<Vec3> value() const;

 private:
  OneEuroParams params_;
  bool has_ = false;
  double last_time_s_ = 0;
  Vec3 x_{}, dx_{};
};

}  // namespace lippmann::vision
