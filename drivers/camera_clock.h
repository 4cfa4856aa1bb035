#pragma once
// Which clock a camera's timestamp is in, and what it marks: the decoding of
// a V4L2 buffer's timestamp flags and the conversion of a stamp of another
// clock to CLOCK_MONOTONIC, the appliance's one clock (common/clock.h).
// Pure: the clocks are read by the caller (sample_clocks) and passed in.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>

#include "drivers/frame.h"

namespace lippmann::drivers {

/// The clocks a camera's stamp can be in, read one right after the other
/// (within a microsecond): the offsets between them convert a stamp of one
/// to another. CLOCK_BOOTTIME runs ahead of CLOCK_MONOTONIC by the time the
/// system was suspended; CLOCK_REALTIME is the wall clock.
struct ClockSample {
  std::int64_t monotonic_ns = 0;
  std::int64_t boottime_ns = 0;
  std::int64_t realtime_ns = 0;
};
ClockSample sample_clocks();

enum class StampClock { monotonic, boottime, realtime };

/// A stamp older than this at the time it is looked at, or further ahead,
/// is no recent time of that clock. Ahead: vivid stamps "end of frame" 0.9
/// of a period after it draws the frame, which it hands over at once.
inline constexpr std::int64_t kStampMaxAgeNs = 5'000'000'000;
inline constexpr std::int64_t kStampMaxAheadNs = 1'000'000'000;

/// The clock among `candidates` whose reading in `now` the stamp is nearest
/// to, within [now - kStampMaxAgeNs, now + kStampMaxAheadNs]; nothing when
/// it is a recent time of none. Ties go to the earlier candidate. Nearest is
/// right whenever the clocks are further apart than twice the stamp's age
/// (a frame is tens of ms old); when they are closer, the wrong choice costs
/// less than their offset.
std::optional<StampClock> clock_of_stamp(std::int64_t stamp_ns, const ClockSample& now,
                                         std::initializer_list<StampClock> candidates);

/// `stamp_ns` of `clock` as CLOCK_MONOTONIC, by the offset between the two in `now`.
std::int64_t to_monotonic_ns(std::int64_t stamp_ns, StampClock clock, const ClockSample& now);

/// A camera timestamp brought to CLOCK_MONOTONIC.
struct MonotonicStamp {
  enum class How {
    as_reported,  ///< the driver said CLOCK_MONOTONIC
    converted,    ///< of another or an unnamed clock, found (`clock`) and converted
    replaced,     ///< a recent time of no clock: the time the frame was taken from the driver instead
  };
  std::int64_t timestamp_ns = 0;
  TimestampSource source = TimestampSource::unknown;
  How how = How::as_reported;
  StampClock clock = StampClock::monotonic;  ///< the stamp's clock, unless replaced
};

/// A V4L2 buffer's timestamp (its `flags`, the stamp in ns) taken from the
/// driver when the clocks read `dequeued`.
/// - V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC: as it is.
/// - _COPY (an m2m device, the time a writer gave) or _UNKNOWN (v4l2loopback
///   0.12 sets no timestamp flags at all): the clock is looked for among
///   monotonic, realtime and boottime and the stamp converted; a stamp of
///   none is replaced by `dequeued.monotonic_ns`.
/// What the stamp marks is the V4L2_BUF_FLAG_TSTAMP_SRC_* field (SOE: start
/// of exposure; EOF, which is 0: the end of the frame) when the stamp is the
/// driver's (monotonic) or was copied with its field (_COPY); a driver that
/// does not say which clock does not say what it marks either, and a
/// replaced stamp marks nothing known: unknown.
MonotonicStamp decode_v4l2_stamp(std::uint32_t flags, std::int64_t stamp_ns, const ClockSample& dequeued);

/// A libcamera frame's time: controls::SensorTimestamp when the request's
/// metadata has it (the start of exposure of the first line), else the
/// buffer's timestamp (FrameMetadata::timestamp: what it marks is unknown),
/// found among CLOCK_MONOTONIC and CLOCK_BOOTTIME as they read when the frame is
/// taken (`taken`). libcamera 0.0.3 documents SensorTimestamp as CLOCK_BOOTTIME
/// while its pipeline handlers copy the V4L2 buffer's CLOCK_MONOTONIC stamp
/// into it: monotonic is as_reported, boottime converted, neither replaced.
MonotonicStamp decode_libcamera_stamp(std::optional<std::int64_t> sensor_timestamp_ns, std::int64_t buffer_timestamp_ns,
                                      const ClockSample& taken);

/// One line for the log saying what was found about the stamps `what` names:
/// "/dev/video3: V4L2 timestamps of no named clock (...) are CLOCK_MONOTONIC:
/// used as they are". Empty for a stamp as_reported.
std::string describe_conversion(const MonotonicStamp& s, const std::string& what);

/// The frame period from V4L2's timeperframe (numerator / denominator s),
/// else 1 / `fps_fallback` s, else 0 (unknown).
std::int64_t frame_period_ns(std::uint32_t numerator, std::uint32_t denominator, double fps_fallback);

}  // namespace lippmann::drivers
