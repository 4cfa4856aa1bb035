#pragma once
// When the light of a frame leaves the panel (docs/latency.md, "Photon
// time"), pure: the frame being drawn now will be seen at the photon time
// this predicts, and the follower predicts the fingertip to that instant.
//   headless: when present() returns (now + what presenting has cost of
//             late): the frame is "shown" when it is in the sink;
//   a panel:  the vblank its flip waits for (after now + the present cost),
//             plus half a refresh: the panel scans out top to bottom, the
//             middle row half a period after the flip event's timestamp.
// The refresh period comes from the flip events themselves (the smallest
// recent interval: a missed vblank doubles one), so a panel's mode need not
// be asked; the phase from the last flip.

#include <cstdint>
#include <deque>

namespace lippmann::daemon {

class PhotonClock {
 public:
  /// A frame's present took from start_ns to end_ns (its draw and the sink).
  void presented(std::int64_t start_ns, std::int64_t end_ns);
  /// Moving a layer took this long (the CPU renderer redraws what it covers
  /// then, before the present).
  void moved(std::int64_t ns);
  /// A flip completed at flip_ns (the kernel's vblank timestamp).
  void flipped(std::int64_t flip_ns);
  /// The output changed (a panel opened, or headless): flips start afresh.
  void restart();

  /// The photon time of a frame whose present starts at now_ns.
  std::int64_t expected_photon_ns(std::int64_t now_ns) const {
    return photon_of_ready(now_ns + move_cost_ns() + present_cost_ns());
  }
  /// The photon time of a frame handed to the sink at ready_ns.
  std::int64_t photon_of_ready(std::int64_t ready_ns) const;
  /// The photon time of a frame whose flip completed at flip_ns.
  std::int64_t photon_of_flip(std::int64_t flip_ns) const { return flip_ns + period_ns() / 2; }
  /// The refresh period seen (0: headless, or fewer than two flips).
  std::int64_t period_ns() const;
  /// What presenting a frame has cost lately (ns): the median of the last
  /// frames, so that the periodic slow one (a PNG written every k-th frame
  /// headless) does not make every other frame's photon time late.
  std::int64_t present_cost_ns() const { return median(costs_); }
  std::int64_t move_cost_ns() const { return median(moves_); }

 private:
  static std::int64_t median(const std::deque<std::int64_t>& v);
  std::deque<std::int64_t> costs_, moves_;  // the recent presents' and moves' costs
  std::deque<std::int64_t> flips_;          // the recent flip timestamps
};

}  // namespace lippmann::daemon
