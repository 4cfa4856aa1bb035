#pragma once
// What only a simulated source knows, beside the production seam
// (stereo_source.h): the fingertip's true position at any instant and behind
// the pair delivered last, how long rendering that pair took, and the simulated user who touches the
// calibration marker shown on the display. Real cameras have no probe
// (Cameras::simulation() is null), so nothing on the production path asks
// for the truth.

#include <cstdint>
#include <optional>

#include "vision/geometry.h"

namespace lippmann::daemon {

class SimulationProbe {
 public:
  virtual ~SimulationProbe() = default;
  /// The fingertip's true position (display frame) for the pair poll()
  /// delivered last: truth_at the later of its two exposure midpoints (the
  /// instant its tracked tip is for; with skew the other view saw the
  /// finger earlier). Nothing while the hand is away or before any pair.
  virtual std::optional<vision::Vec3> truth_display_mm() const = 0;
  /// The simulated fingertip (display frame) at any instant t_ns
  /// (CLOCK_MONOTONIC): on the path the simulated user follows, at the
  /// calibration marker while one is shown, nothing while the hand is away.
  /// Each simulated image shows it at its exposure's midpoint; it is what
  /// the panel should show at its photon time.
  virtual std::optional<vision::Vec3> truth_at(std::int64_t t_ns) const = 0;
  /// How long rendering that pair took (its two views together).
  virtual std::optional<double> synthesis_us() const = 0;
  /// The display shows a calibration marker at this point (display frame),
  /// or none any more: the simulated user's finger goes there and stays, as
  /// a person's would.
  virtual void marker_shown(std::optional<vision::Vec3> display_mm) = 0;
};

}  // namespace lippmann::daemon
