#pragma once
// Decodes one MJPEG frame (a JPEG image) to packed BGR with libjpeg-turbo.
// Pure computation on a buffer: the V4L2 driver calls it on what it dequeued.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/image.h"

namespace lippmann::drivers {

struct DecodedImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;  ///< width * height * 3 bytes
  /// The pixels, marked as what they are: colour through a lossy codec.
  common::ImageView view() const {
    return {
        bgr.data(), width, height, std::size_t(width) * 3, common::PixelFormat::bgr8, common::ChromaFidelity::lossy};
  }
};

/// Without an expected size, the largest frame decode_mjpeg accepts (as the
/// rig file's image_px): 16384 a side, 64 Mpx.
constexpr int kMaxMjpegSide = 16384;
constexpr std::uint64_t kMaxMjpegPixels = std::uint64_t(8192) * 8192;

/// False (with `error` set) when the data is not a decodable JPEG, or
/// decodes only with libjpeg's corrupt-data warnings (a truncated frame,
/// its missing rows filled in grey): USB cameras send the odd corrupt frame,
/// which the caller skips. The header's
/// size is checked before anything is allocated for the image: against
/// `expected_width` x `expected_height` (the negotiated format) when they
/// are given (> 0), else against kMaxMjpegSide and kMaxMjpegPixels; a
/// mismatch is a rejected frame, as is an allocation that fails. Never throws.
bool decode_mjpeg(const std::uint8_t* data, std::size_t size, DecodedImage& out, std::string& error,
                  int expected_width = 0, int expected_height = 0);

/// Encodes packed BGR as JPEG (for tests that feed MJPEG into a loopback camera).
std::vector<std::uint8_t> encode_jpeg_bgr(const std::uint8_t* bgr, int width, int height, int quality);

}  // namespace lippmann::drivers
