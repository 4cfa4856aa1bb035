#pragma once
// One captured image as every camera driver hands it over, whatever the
// interface (V4L2, libcamera) it came through.

#include <cstdint>
#include <vector>

#include "common/image.h"

namespace lippmann::drivers {

struct Frame {
  int width = 0;
  int height = 0;
  int stride_bytes = 0;  ///< bytes from one row to the next in `data`
  /// MJPEG from a camera is decoded to bgr8 by the driver, so a Frame carries
  /// only the two layouts the tracker reads.
  common::PixelFormat format = common::PixelFormat::yuyv;
  /// CLOCK_MONOTONIC time at which the driver captured the frame (start of
  /// exposure or end of transfer, whatever the kernel driver reports).
  std::int64_t timestamp_ns = 0;
  /// The driver's frame counter: a gap means frames were dropped.
  std::uint64_t sequence = 0;
  std::vector<std::uint8_t> data;

  /// The tracker's view on these pixels; valid while the frame lives.
  common::ImageView view() const {
    return {data.data(), width, height, static_cast<std::size_t>(stride_bytes), format};
  }

  /// A frame of `image`'s pixels (moved, not copied): what a simulated
  /// camera hands over.
  static Frame from_bgr(common::BgrImage&& image, std::int64_t timestamp_ns, std::uint64_t sequence) {
    Frame f;
    f.width = image.width;
    f.height = image.height;
    f.stride_bytes = image.width * 3;
    f.format = common::PixelFormat::bgr8;
    f.timestamp_ns = timestamp_ns;
    f.sequence = sequence;
    f.data = std::move(image.pixels);
    return f;
  }
};

/// Luma of pixel (x, y) for either format (Bgr24: Rec. 601 weights).
int luma_at(const Frame& frame, int x, int y);

}  // namespace lippmann::drivers
