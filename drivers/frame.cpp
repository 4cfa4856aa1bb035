#include "drivers/frame.h"

namespace lippmann::drivers {

const char* to_string(PixelFormat format) {
  switch (format) {
    case PixelFormat::Yuyv: return "YUYV";
    case PixelFormat::Bgr24: return "BGR24";
  }
  return "?";
}

int bytes_per_pixel(PixelFormat format) { return format == PixelFormat::Yuyv ? 2 : 3; }

int luma_at(const Frame& frame, int x, int y) {
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(frame.stride_bytes);
  if (frame.format == PixelFormat::Yuyv) return frame.data[row + static_cast<std::size_t>(x) * 2];
  const std::uint8_t* p = &frame.data[row + static_cast<std::size_t>(x) * 3];
  return (29 * p[0] + 150 * p[1] + 77 * p[2]) >> 8;
}

}  // namespace lippmann::drivers
