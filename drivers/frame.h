#pragma once
// One captured image as every camera driver hands it over, whatever the
// interface (V4L2, libcamera) it came through.

#include <cstdint>
#include <string>
#include <vector>

namespace lippmann::drivers {

/// Pixel layouts a Frame can carry. MJPEG from a camera is decoded to Bgr24
/// by the driver, so downstream code sees only these two.
enum class PixelFormat {
  Yuyv,   ///< packed 4:2:2, Y0 U Y1 V, 2 bytes a pixel
  Bgr24,  ///< packed B G R, 3 bytes a pixel
};

const char* to_string(PixelFormat format);
int bytes_per_pixel(PixelFormat format);

struct Frame {
  int width = 0;
  int height = 0;
  int stride_bytes = 0;  ///< bytes from one row to the next in `data`
  PixelFormat format = PixelFormat::Yuyv;
  /// CLOCK_MONOTONIC time at which the driver captured the frame (start of
  /// exposure or end of transfer, whatever the kernel driver reports).
  std::int64_t timestamp_ns = 0;
  /// The driver's frame counter: a gap means frames were dropped.
  std::uint64_t sequence = 0;
  std::vector<std::uint8_t> data;
};

/// Luma of pixel (x, y) for either format (Bgr24: Rec. 601 weights).
int luma_at(const Frame& frame, int x, int y);

}  // namespace lippmann::drivers
