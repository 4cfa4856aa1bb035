#include "service/daemon/simulated_timing.h"

#include <algorithm>
#include <cmath>

namespace lippmann::daemon {

std::int64_t CameraClock::period_ns() const {
  return fps > 0 ? std::int64_t(std::llround(1e9 / fps)) : 0;
}

std::int64_t CameraClock::exposure_start_ns(std::uint64_t k) const {
  return first_exposure_ns + std::int64_t(std::llround(double(k) * 1e9 / fps));
}

std::optional<std::uint64_t> CameraClock::newest_exposed(std::int64_t now_ns) const {
  const std::int64_t since_ns = now_ns - exposure_ns - first_exposure_ns;
  if (fps <= 0 || since_ns < 0) return std::nullopt;
  auto k = std::uint64_t(std::floor(double(since_ns) * fps * 1e-9));
  // The rounding of exposure_start_ns, either way.
  while (k > 0 && exposure_start_ns(k) + exposure_ns > now_ns) --k;
  while (exposure_start_ns(k + 1) + exposure_ns <= now_ns) ++k;
  return k;
}

std::uint64_t CameraClock::nearest_frame(std::int64_t t_ns) const {
  if (fps <= 0 || t_ns <= first_exposure_ns) return 0;
  auto k = std::uint64_t(std::floor(double(t_ns - first_exposure_ns) * fps * 1e-9));
  while (k > 0 && exposure_start_ns(k) > t_ns) --k;  // the rounding, either way
  while (exposure_start_ns(k + 1) <= t_ns) ++k;
  return t_ns - exposure_start_ns(k) <= exposure_start_ns(k + 1) - t_ns ? k : k + 1;
}

FrameTimes CameraClock::frame_times(std::int64_t exposure_start_ns) const {
  FrameTimes t;
  t.exposure_start_ns = exposure_start_ns;
  t.exposure_mid_ns = exposure_start_ns + exposure_ns / 2;
  t.exposure_end_ns = exposure_start_ns + exposure_ns;
  // The inverse of Frame::exposure_mid_ns(): an end-of-frame stamp marks the
  // last row read out, half a frame period (a rolling shutter's readout)
  // after the middle row's exposure ended.
  t.stamp_ns = stamps == drivers::TimestampSource::end_of_frame ? t.exposure_mid_ns + exposure_ns / 2 + period_ns() / 2
                                                                : t.exposure_start_ns;
  // A driver cannot stamp a frame's last row after handing the frame over.
  t.arrival_ns = std::max(t.exposure_end_ns + transfer_ns, t.stamp_ns);
  return t;
}

void CameraClock::stamp(drivers::Frame& frame, const FrameTimes& times, std::int64_t jitter_ns) const {
  frame.timestamp_ns = times.stamp_ns + jitter_ns;
  frame.timestamp_source = stamps;
  frame.exposure_ns = exposure_ns;
  frame.frame_period_ns = period_ns();
}

std::array<CameraClock, 2> camera_timings(const SimulationConfig& sim, std::int64_t start_ns) {
  CameraClock left;
  left.first_exposure_ns = start_ns;
  left.fps = sim.fps;
  left.exposure_ns = std::int64_t(std::llround(sim.exposure_ms * 1e6));
  left.transfer_ns = std::int64_t(std::llround(sim.transfer_ms * 1e6));
  left.stamps = sim.timestamps;
  CameraClock right = left;
  right.first_exposure_ns = start_ns + std::int64_t(std::llround(sim.skew_ms * 1e6));
  if (sim.fps_right > 0) right.fps = sim.fps_right;
  return {left, right};
}

StampJitter::StampJitter(const SimulationConfig& sim, int camera)
    : jitter_ns_(sim.jitter_ms * 1e6),
      distribution_(sim.jitter_distribution),
      rng_(std::uint64_t(sim.seed) * 2 + std::uint64_t(camera)) {}

std::int64_t StampJitter::next_ns() {
  if (jitter_ns_ <= 0) return 0;
  if (distribution_ == SimulationConfig::Jitter::uniform)
    return std::int64_t(std::llround(std::uniform_real_distribution<double>(-jitter_ns_, jitter_ns_)(rng_)));
  return std::int64_t(std::llround(std::normal_distribution<double>(0, jitter_ns_)(rng_)));
}

}  // namespace lippmann::daemon
