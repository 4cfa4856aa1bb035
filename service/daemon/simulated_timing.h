#pragma once
// When a simulated camera exposes its frames, when they arrive and what its
// driver stamps on them: pure arithmetic on CLOCK_MONOTONIC nanoseconds, so
// that the camera thread and the tests agree on every instant. The image of
// a frame shows the hand at its exposure's midpoint; a driver reports a stamp
// from which drivers::Frame::exposure_mid_ns() gives that midpoint back.

#include <array>
#include <cstdint>
#include <optional>
#include <random>

#include "drivers/frame.h"
#include "service/daemon/config.h"

namespace lippmann::daemon {

/// The instants of one frame.
struct FrameTimes {
  std::int64_t exposure_start_ns = 0;
  std::int64_t exposure_mid_ns = 0;  ///< the instant the image shows
  std::int64_t exposure_end_ns = 0;
  std::int64_t stamp_ns = 0;    ///< what the driver reports, before jitter
  std::int64_t arrival_ns = 0;  ///< when the frame is handed over (never before its stamp)
};

/// One camera's clock and its driver's habits.
struct CameraClock {
  std::int64_t first_exposure_ns = 0;  ///< the start of frame 0's exposure
  double fps = 30;                     ///< 0: free-running (each frame is exposed when the camera asks)
  std::int64_t exposure_ns = 10'000'000;
  std::int64_t transfer_ns = 15'000'000;
  drivers::TimestampSource stamps = drivers::TimestampSource::start_of_exposure;

  /// The frame period as a driver reports it (0: free-running, unknown).
  std::int64_t period_ns() const;
  /// Frame k's exposure start on the camera's clock (fps > 0): from the
  /// first frame, not the previous one, so 29.97 fps does not drift by rounding.
  std::int64_t exposure_start_ns(std::uint64_t k) const;
  /// The newest frame whose exposure has ended by now_ns (fps > 0), if any.
  std::optional<std::uint64_t> newest_exposed(std::int64_t now_ns) const;
  /// The frame whose exposure starts nearest t_ns (fps > 0; frame 0 before the first).
  std::uint64_t nearest_frame(std::int64_t t_ns) const;
  /// The instants of a frame that starts exposing at exposure_start_ns.
  FrameTimes frame_times(std::int64_t exposure_start_ns) const;
  /// Stamps `frame` as the driver would: `times.stamp_ns` plus `jitter_ns`,
  /// what the stamp marks, the exposure and the frame period.
  void stamp(drivers::Frame& frame, const FrameTimes& times, std::int64_t jitter_ns) const;
};

/// The two cameras' clocks as [simulation] sets them, the left's first
/// exposure starting at start_ns, the right's skew_ms later.
std::array<CameraClock, 2> camera_timings(const SimulationConfig& sim, std::int64_t start_ns);

/// The noise on a camera's timestamps (simulation.jitter_ms and
/// jitter_distribution), seeded: one per camera.
class StampJitter {
 public:
  StampJitter(const SimulationConfig& sim, int camera);
  std::int64_t next_ns();

 private:
  double jitter_ns_;
  SimulationConfig::Jitter distribution_;
  std::mt19937_64 rng_;
};

}  // namespace lippmann::daemon
