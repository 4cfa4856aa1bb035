#include "drivers/camera_clock.h"

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <rapidcheck/gtest.h>

#include <cstdlib>

namespace lippmann::drivers {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000 * kMs;

// A machine up for an hour that slept 20 minutes of it, on 2026-12-24.
constexpr ClockSample kNow{.monotonic_ns = 2400 * kS, .boottime_ns = 3600 * kS, .realtime_ns = 1'798'070'400 * kS};

TEST(CameraClock, MonotonicStampsAreTakenAsTheyAreWithWhatTheyMark) {
  // UVC: monotonic, start of exposure.
  MonotonicStamp s =
      decode_v4l2_stamp(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE, 2399 * kS, kNow);
  EXPECT_EQ(s.timestamp_ns, 2399 * kS);
  EXPECT_EQ(s.source, TimestampSource::start_of_exposure);
  EXPECT_EQ(s.how, MonotonicStamp::How::as_reported);
  EXPECT_TRUE(describe_conversion(s, "x").empty());
  // vivid and vimc: monotonic, end of frame (the field's 0), even when the
  // stamp is far from now (a driver that says monotonic is believed).
  s = decode_v4l2_stamp(V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_DONE, 7 * kS, kNow);
  EXPECT_EQ(s.timestamp_ns, 7 * kS);
  EXPECT_EQ(s.source, TimestampSource::end_of_frame);
  EXPECT_EQ(s.how, MonotonicStamp::How::as_reported);
}

TEST(CameraClock, AStampOfNoNamedClockIsFoundAndSaysNothingOfWhatItMarks) {
  // v4l2loopback 0.12: no timestamp flags, the writer's time in CLOCK_MONOTONIC.
  const MonotonicStamp s = decode_v4l2_stamp(V4L2_BUF_FLAG_MAPPED, 2400 * kS - 30 * kMs, kNow);
  EXPECT_EQ(s.how, MonotonicStamp::How::converted);
  EXPECT_EQ(s.clock, StampClock::monotonic);
  EXPECT_EQ(s.timestamp_ns, 2400 * kS - 30 * kMs);
  EXPECT_EQ(s.source, TimestampSource::unknown);
  EXPECT_EQ(describe_conversion(s, "/dev/video3: V4L2 timestamps of no named clock"),
            "/dev/video3: V4L2 timestamps of no named clock are CLOCK_MONOTONIC: used as they are");
}

TEST(CameraClock, ACopiedWallClockStampIsConvertedAndKeepsWhatItMarks) {
  const MonotonicStamp s =
      decode_v4l2_stamp(V4L2_BUF_FLAG_TIMESTAMP_COPY | V4L2_BUF_FLAG_TSTAMP_SRC_SOE, kNow.realtime_ns - 45 * kMs, kNow);
  EXPECT_EQ(s.how, MonotonicStamp::How::converted);
  EXPECT_EQ(s.clock, StampClock::realtime);
  EXPECT_EQ(s.timestamp_ns, kNow.monotonic_ns - 45 * kMs);
  EXPECT_EQ(s.source, TimestampSource::start_of_exposure);
  EXPECT_EQ(describe_conversion(s, "copied stamps"), "copied stamps are CLOCK_REALTIME: converted to CLOCK_MONOTONIC");
}

TEST(CameraClock, AStampOfNoRecentTimeIsReplacedByTheDequeueTime) {
  for (const std::int64_t stamp : {std::int64_t{0}, kNow.monotonic_ns - 6 * kS, kNow.realtime_ns + 2 * kS}) {
    const MonotonicStamp s = decode_v4l2_stamp(V4L2_BUF_FLAG_TIMESTAMP_COPY, stamp, kNow);
    EXPECT_EQ(s.how, MonotonicStamp::How::replaced) << stamp;
    EXPECT_EQ(s.timestamp_ns, kNow.monotonic_ns);
    EXPECT_EQ(s.source, TimestampSource::unknown);
    EXPECT_NE(describe_conversion(s, "stamps").find("no clock"), std::string::npos);
  }
}

TEST(CameraClock, BoottimeAfterASuspendIsToldFromMonotonic) {
  // libcamera documents SensorTimestamp as CLOCK_BOOTTIME; its pipelines copy
  // the V4L2 buffer's CLOCK_MONOTONIC stamp. Both are recognised.
  const auto both = {StampClock::monotonic, StampClock::boottime};
  EXPECT_EQ(clock_of_stamp(kNow.boottime_ns - 30 * kMs, kNow, both), StampClock::boottime);
  EXPECT_EQ(to_monotonic_ns(kNow.boottime_ns - 30 * kMs, StampClock::boottime, kNow), kNow.monotonic_ns - 30 * kMs);
  EXPECT_EQ(clock_of_stamp(kNow.monotonic_ns - 30 * kMs, kNow, both), StampClock::monotonic);
  // Never suspended: the two are one; the tie goes to the first named.
  const ClockSample awake{.monotonic_ns = 100 * kS, .boottime_ns = 100 * kS, .realtime_ns = 0};
  EXPECT_EQ(clock_of_stamp(99 * kS, awake, both), StampClock::monotonic);
  EXPECT_EQ(clock_of_stamp(99 * kS, awake, {StampClock::boottime, StampClock::monotonic}), StampClock::boottime);
  EXPECT_FALSE(clock_of_stamp(99 * kS, awake, {StampClock::realtime}));
}

TEST(CameraClock, LibcameraSensorTimestampsInEitherDocumentedClock) {
  // What 0.0.3's pipelines do: the V4L2 buffer's monotonic stamp, copied.
  MonotonicStamp s = decode_libcamera_stamp(kNow.monotonic_ns - 40 * kMs, kNow.monotonic_ns - 40 * kMs, kNow);
  EXPECT_EQ(s.how, MonotonicStamp::How::as_reported);
  EXPECT_EQ(s.timestamp_ns, kNow.monotonic_ns - 40 * kMs);
  EXPECT_EQ(s.source, TimestampSource::start_of_exposure);
  // What its documentation says: CLOCK_BOOTTIME.
  s = decode_libcamera_stamp(kNow.boottime_ns - 40 * kMs, 0, kNow);
  EXPECT_EQ(s.how, MonotonicStamp::How::converted);
  EXPECT_EQ(s.clock, StampClock::boottime);
  EXPECT_EQ(s.timestamp_ns, kNow.monotonic_ns - 40 * kMs);
  EXPECT_EQ(s.source, TimestampSource::start_of_exposure);
  EXPECT_EQ(describe_conversion(s, "SensorTimestamp stamps"),
            "SensorTimestamp stamps are CLOCK_BOOTTIME: converted to CLOCK_MONOTONIC");
  // No SensorTimestamp: the buffer's, which says nothing of what it marks.
  s = decode_libcamera_stamp(std::nullopt, kNow.monotonic_ns - 40 * kMs, kNow);
  EXPECT_EQ(s.timestamp_ns, kNow.monotonic_ns - 40 * kMs);
  EXPECT_EQ(s.source, TimestampSource::unknown);
  // Neither a recent time: the completion's.
  s = decode_libcamera_stamp(std::int64_t{0}, 0, kNow);
  EXPECT_EQ(s.how, MonotonicStamp::How::replaced);
  EXPECT_EQ(s.timestamp_ns, kNow.monotonic_ns);
  EXPECT_EQ(s.source, TimestampSource::unknown);
}

// Whatever the clocks' offsets and the frame's age, a stamp comes back as
// the monotonic time it stands for, exactly when the clocks are further apart
// than twice its age, and within their offset when they are not.
RC_GTEST_PROP(CameraClock, ConversionRecoversTheInstant, ()) {
  const std::int64_t mono = *rc::gen::inRange<std::int64_t>(10 * kS, 1'000'000 * kS);
  const std::int64_t suspended = *rc::gen::inRange<std::int64_t>(0, 100'000 * kS);
  const ClockSample now{.monotonic_ns = mono, .boottime_ns = mono + suspended, .realtime_ns = 1'700'000'000 * kS};
  const std::int64_t age = *rc::gen::inRange<std::int64_t>(-500 * kMs, 4 * kS);
  const auto clock = *rc::gen::element(StampClock::monotonic, StampClock::boottime, StampClock::realtime);
  const std::int64_t stamp = (clock == StampClock::boottime   ? now.boottime_ns
                              : clock == StampClock::realtime ? now.realtime_ns
                                                              : now.monotonic_ns) -
                             age;
  const auto found = clock_of_stamp(stamp, now, {StampClock::monotonic, StampClock::realtime, StampClock::boottime});
  RC_ASSERT(found.has_value());
  const std::int64_t error = to_monotonic_ns(stamp, *found, now) - (mono - age);
  if (clock == StampClock::realtime || suspended > 2 * std::abs(age)) RC_ASSERT(error == 0);
  RC_ASSERT(std::abs(error) <= suspended);
}

TEST(CameraClock, TheFramePeriodIsTheNegotiatedOneElseTheConfiguredRate) {
  EXPECT_EQ(frame_period_ns(1, 30, 15), 33'333'333);
  EXPECT_EQ(frame_period_ns(1001, 30000, 0), 33'366'667);  // 29.97 frames/s
  EXPECT_EQ(frame_period_ns(0, 0, 25), 40 * kMs);          // the driver does not say
  EXPECT_EQ(frame_period_ns(1, 0, 0), 0);                  // nor does anyone: unknown
}

}  // namespace
}  // namespace lippmann::drivers
