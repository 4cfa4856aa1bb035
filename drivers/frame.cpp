#include "drivers/frame.h"

#include <algorithm>

namespace lippmann::drivers {

const char* to_string(TimestampSource s) {
  switch (s) {
    case TimestampSource::start_of_exposure:
      return "start_of_exposure";
    case TimestampSource::end_of_frame:
      return "end_of_frame";
    case TimestampSource::unknown:
      break;
  }
  return "unknown";
}

std::int64_t Frame::exposure_mid_ns() const {
  const std::int64_t exposure = exposure_ns > 0 ? exposure_ns : std::max<std::int64_t>(frame_period_ns, 0);
  if (timestamp_source == TimestampSource::start_of_exposure) return timestamp_ns + exposure / 2;
  return timestamp_ns - std::max<std::int64_t>(frame_period_ns, 0) / 2 - exposure / 2;
}

int luma_at(const Frame& frame, int x, int y) {
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(frame.stride_bytes);
  if (frame.format == common::PixelFormat::yuyv) return frame.data[row + static_cast<std::size_t>(x) * 2];
  const std::uint8_t* p = &frame.data[row + static_cast<std::size_t>(x) * 3];
  return (29 * p[0] + 150 * p[1] + 77 * p[2]) >> 8;
}

}  // namespace lippmann::drivers
