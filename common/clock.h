#pragma once
// CLOCK_MONOTONIC now, in ns: the one clock of the appliance's timestamps
// (V4L2 and libcamera frames, page-flip events, timerfds, the daemon's own
// stamps), so that they can be compared and subtracted.

#include <cstdint>
#include <ctime>

namespace lippmann::common {

inline std::int64_t monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace lippmann::common
