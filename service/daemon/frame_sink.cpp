#include "service/daemon/frame_sink.h"

namespace lippmann::daemon {

render::ImageRGBA8 xrgb_to_rgba(const std::uint8_t* pixels, std::size_t pitch_bytes, int width, int height) {
  render::ImageRGBA8 out(width, height);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = pixels + std::size_t(y) * pitch_bytes;
    std::uint8_t* dst = out.row(y);
    for (int x = 0; x < width; ++x, src += 4, dst += 4) {
      dst[0] = src[2];
      dst[1] = src[1];
      dst[2] = src[0];
      dst[3] = 255;
    }
  }
  return out;
}

}  // namespace lippmann::daemon
