#pragma once
// CLOCK_MONOTONIC now, in ns: the one clock of the appliance's timestamps
// (V4L2 and libcamera frames, page-flip events, timerfds, the daemon's own
// stamps), so that they can be compared and subtracted.

#include <array>
#include <cstdint>
#include <ctime>
#include <string>

namespace lippmann::common {

inline std::int64_t monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// The wall clock now in UTC, "2026-12-24T18:07:35Z": the time files and
/// markers record for people to read (never compared with the stamps above).
inline std::string utc_now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  std::array<char, 32> buf{};
  const std::size_t n = std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%SZ", &tm);  // 0: did not fit
  return {buf.data(), n};
}

}  // namespace lippmann::common
