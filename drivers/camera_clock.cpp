#include "drivers/camera_clock.h"

#include <linux/videodev2.h>

#include <cmath>
#include <ctime>

namespace lippmann::drivers {
namespace {

std::int64_t read_ns(clockid_t id) {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// One row per StampClock, in its order.
struct ClockRow {
  const char* name;
  std::int64_t ClockSample::*reading;
};
constexpr ClockRow kClocks[] = {
    {"CLOCK_MONOTONIC", &ClockSample::monotonic_ns},
    {"CLOCK_BOOTTIME", &ClockSample::boottime_ns},
    {"CLOCK_REALTIME", &ClockSample::realtime_ns},
};

const ClockRow& row(StampClock c) {
  return kClocks[static_cast<std::size_t>(c)];
}

std::int64_t reading(const ClockSample& now, StampClock c) {
  return now.*row(c).reading;
}

}  // namespace

ClockSample sample_clocks() {
  return {read_ns(CLOCK_MONOTONIC), read_ns(CLOCK_BOOTTIME), read_ns(CLOCK_REALTIME)};
}

std::optional<StampClock> clock_of_stamp(std::int64_t stamp_ns, const ClockSample& now,
                                         std::initializer_list<StampClock> candidates) {
  std::optional<StampClock> best;
  std::int64_t best_distance_ns = 0;
  for (StampClock c : candidates) {
    const std::int64_t age_ns = reading(now, c) - stamp_ns;
    if (age_ns > kStampMaxAgeNs || age_ns < -kStampMaxAheadNs) continue;
    const std::int64_t distance_ns = std::abs(age_ns);
    if (!best || distance_ns < best_distance_ns) {
      best = c;
      best_distance_ns = distance_ns;
    }
  }
  return best;
}

std::int64_t to_monotonic_ns(std::int64_t stamp_ns, StampClock clock, const ClockSample& now) {
  return stamp_ns - (reading(now, clock) - now.monotonic_ns);
}

MonotonicStamp decode_v4l2_stamp(std::uint32_t flags, std::int64_t stamp_ns, const ClockSample& dequeued) {
  const std::uint32_t type = flags & V4L2_BUF_FLAG_TIMESTAMP_MASK;
  const TimestampSource marked = (flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE
                                     ? TimestampSource::start_of_exposure
                                     : TimestampSource::end_of_frame;
  MonotonicStamp s;
  if (type == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    s.timestamp_ns = stamp_ns;
    s.source = marked;
    return s;
  }
  const auto clock =
      clock_of_stamp(stamp_ns, dequeued, {StampClock::monotonic, StampClock::realtime, StampClock::boottime});
  if (!clock) {
    s.timestamp_ns = dequeued.monotonic_ns;
    s.how = MonotonicStamp::How::replaced;
    return s;
  }
  s.timestamp_ns = to_monotonic_ns(stamp_ns, *clock, dequeued);
  s.source = type == V4L2_BUF_FLAG_TIMESTAMP_COPY ? marked : TimestampSource::unknown;
  s.how = MonotonicStamp::How::converted;
  s.clock = *clock;
  return s;
}

MonotonicStamp decode_libcamera_stamp(std::optional<std::int64_t> sensor_timestamp_ns, std::int64_t buffer_timestamp_ns,
                                      const ClockSample& taken) {
  const std::int64_t stamp_ns = sensor_timestamp_ns.value_or(buffer_timestamp_ns);
  MonotonicStamp s;
  const auto clock = clock_of_stamp(stamp_ns, taken, {StampClock::monotonic, StampClock::boottime});
  if (!clock) {
    s.timestamp_ns = taken.monotonic_ns;
    s.how = MonotonicStamp::How::replaced;
    return s;
  }
  s.timestamp_ns = to_monotonic_ns(stamp_ns, *clock, taken);
  s.source = sensor_timestamp_ns ? TimestampSource::start_of_exposure : TimestampSource::unknown;
  s.how = *clock == StampClock::monotonic ? MonotonicStamp::How::as_reported : MonotonicStamp::How::converted;
  s.clock = *clock;
  return s;
}

std::string describe_conversion(const MonotonicStamp& s, const std::string& what) {
  switch (s.how) {
    case MonotonicStamp::How::as_reported:
      return {};
    case MonotonicStamp::How::converted:
      if (s.clock == StampClock::monotonic) return what + " are CLOCK_MONOTONIC: used as they are";
      return what + " are " + row(s.clock).name + ": converted to CLOCK_MONOTONIC";
    case MonotonicStamp::How::replaced:
      break;
  }
  return what + " are a recent time of no clock: the time each frame is taken from the driver is used instead";
}

std::int64_t frame_period_ns(std::uint32_t numerator, std::uint32_t denominator, double fps_fallback) {
  if (numerator != 0 && denominator != 0)
    return static_cast<std::int64_t>(std::llround(1e9 * static_cast<double>(numerator) / denominator));
  if (fps_fallback > 0) return static_cast<std::int64_t>(std::llround(1e9 / fps_fallback));
  return 0;
}

}  // namespace lippmann::drivers
