#pragma once
// Decodes one MJPEG frame (a JPEG image) to packed BGR with libjpeg-turbo.
// Pure computation on a buffer: the V4L2 driver calls it on what it dequeued.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace lippmann::drivers {

struct DecodedImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;  ///< width * height * 3 bytes
};

/// False (with `error` set) when the data is not a decodable JPEG: USB
/// cameras send the odd corrupt frame, which the caller skips.
bool decode_mjpeg(const std::uint8_t* data, std::size_t size, DecodedImage& out, std::string& error);

/// Encodes packed BGR as JPEG (for tests that feed MJPEG into a loopback camera).
std::vector<std::uint8_t> encode_jpeg_bgr(const std::uint8_t* bgr, int width, int height, int quality);

}  // namespace lippmann::drivers
