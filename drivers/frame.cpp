#include "drivers/frame.h"

namespace lippmann::drivers {

int luma_at(const Frame& frame, int x, int y) {
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(frame.stride_bytes);
  if (frame.format == common::PixelFormat::yuyv) return frame.data[row + static_cast<std::size_t>(x) * 2];
  const std::uint8_t* p = &frame.data[row + static_cast<std::size_t>(x) * 3];
  return (29 * p[0] + 150 * p[1] + 77 * p[2]) >> 8;
}

}  // namespace lippmann::drivers
