#pragma once
// The paths the simulated user's fingertip takes (simulation.path), in the
// display frame, as pure functions of the time since the daemon started: the
// camera thread renders each frame at its exposure's midpoint and the truth
// is asked for at any other instant (a presented frame's photon time), so the
// path at t must never depend on who asked before. Seeded paths (reach,
// tremor) repeat with simulation.seed.

#include <array>
#include <cstdint>
#include <optional>

#include "service/daemon/config.h"
#include "vision/geometry.h"

namespace lippmann::daemon {

/// A point-to-point move of least jerk (Flash and Hogan, 1985), the shape of
/// a human reach: s(u) = 10 u^3 - 15 u^4 + 6 u^5 of the distance at u = t /
/// duration, at rest with no acceleration at both ends, its peak speed 1.875
/// distance / duration at the middle. Before the start it is at `from`,
/// after the end at `to`.
struct MinimumJerk {
  vision::Vec3 from_mm, to_mm;
  double duration_s = 1;

  vision::Vec3 position_mm(double t_s) const;
  vision::Vec3 velocity_mm_s(double t_s) const;
  vision::Vec3 acceleration_mm_s2(double t_s) const;
};

/// The reach path's rules.
struct ReachLimits {
  static constexpr double kMinDistanceMm = 50, kMaxDistanceMm = 150;
  static constexpr double kMinMoveS = 0.3, kMaxMoveS = 0.8;
  static constexpr double kMinHoldS = 0.5, kMaxHoldS = 2.0;
  /// The points lie within this of center_mm (display frame): inside the
  /// seed's array (162 x 122 mm) and the layer's depth range around z = 18.
  static constexpr vision::Vec3 kHalfExtentMm{60, 45, 12};
  /// The path is drawn in blocks of this many reaches, each block from
  /// (seed, block) alone: the reach under way at any t costs the same.
  static constexpr int kReachesPerBlock = 8;
  static constexpr double kBlockS = kReachesPerBlock * 0.5 * (kMinMoveS + kMaxMoveS + kMinHoldS + kMaxHoldS);
};

/// One reach: a move starting at start_s (path time), then a hold at its end.
struct Reach {
  double start_s = 0;
  MinimumJerk move;
  double hold_s = 0;
};

/// The reach under way (moving or holding) at path time t_s >= 0.
Reach reach_at(std::uint32_t seed, const vision::Vec3& center_mm, double t_s);

/// A still finger's physiological tremor: along one direction, at a
/// frequency in 8-12 Hz, its amplitude wandering slowly within 0.1-0.3 mm.
struct Tremor {
  static constexpr double kMinHz = 8, kMaxHz = 12;
  static constexpr double kMinAmplitudeMm = 0.1, kMaxAmplitudeMm = 0.3;
  /// How fast the amplitude wanders between its bounds.
  static constexpr double kWanderHz = 0.3;
  vision::Vec3 direction{1, 0, 0};  ///< unit
  double frequency_hz = 10;
  double phase_rad = 0, wander_phase_rad = 0;
  double amplitude_lo_mm = 0.1, amplitude_hi_mm = 0.3;  ///< within the bounds above

  /// The displacement from the resting point at path time t_s.
  vision::Vec3 offset_mm(double t_s) const;
};

/// The tremor of simulation.seed.
Tremor tremor_of(std::uint32_t seed);

/// The path's fingertip in the display frame at time t_s since the start, or
/// nothing while the hand is away (before arrive_s, then the present/absent
/// cycle). Path time, which the circle, the reaches and the tremor follow,
/// starts when the user arrives and runs on while the hand is away.
std::optional<vision::Vec3> simulated_tip_display(const SimulationConfig& sim, double t_s);

}  // namespace lippmann::daemon
