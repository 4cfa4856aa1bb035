#pragma once
// PNG and JPEG codecs on memory buffers, with libpng and libjpeg-turbo
// directly: pure computation, no OpenCV (its imgcodecs module pulls GDAL and
// some 150 packages into the appliance; docs/packaging.md). Used by the
// image files (formats/image_io) and by the MJPEG cameras (drivers/).
//
// Decoding never throws and never exits: both libraries report fatal errors
// through callbacks that must not return, which jump back to the call. The
// size a header declares is checked against DecodeLimits before anything is
// allocated for the pixels.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lippmann::formats {

/// Packed 8-bit pixels: B, G, R (the tracker's frames) or R, G, B, A.
enum class PixelLayout { bgr, rgba };

struct DecodedPixels {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< width * height * (3 or 4) bytes
};

/// What a header may declare: exactly expected_width x expected_height when
/// both are > 0, else at most max_side a side and max_pixels in all.
struct DecodeLimits {
  int expected_width = 0, expected_height = 0;
  std::uint32_t max_side = 16384;
  std::uint64_t max_pixels = std::uint64_t(8192) * 8192;
};

enum class DecodeStatus { decoded, failed, unexpected_size, over_limit, no_memory };

/// The outcome, with what the header said and, for `failed` and
/// `no_memory`, the library's (or the allocator's) message.
struct DecodeReport {
  DecodeStatus status = DecodeStatus::failed;
  std::uint32_t width = 0, height = 0;
  std::size_t bytes = 0;  ///< what the pixels needed
  /// decoded: libjpeg's corrupt-data warnings (a truncated stream is decoded
  /// with its missing rows filled in, and says so here); 0 for a clean image.
  int warnings = 0;
  char detail[200] = {};
};

/// A JPEG (baseline or progressive; grey, YCbCr, RGB, CMYK or YCCK) as 8-bit
/// pixels in `layout`; alpha is 255. CMYK is converted as OpenCV converts it
/// (Adobe's inverted CMYK), so that the pixels equal what cv::imdecode gave.
DecodeReport decode_jpeg(const std::uint8_t* data, std::size_t size, PixelLayout layout, const DecodeLimits& limits,
                         DecodedPixels& out) noexcept;

/// A PNG (any colour type and bit depth, interlaced or not) as RGBA8:
/// palettes and low bit depths expanded, tRNS as alpha, grey copied to R, G
/// and B, a missing alpha 255, 16-bit samples rounded to 8 (v + 128) / 257
/// (= round(v / 257), as cv::Mat::convertTo(CV_8U, 1 / 257.)). gAMA, cHRM and
/// ICC profiles are ignored, as OpenCV ignores them. One difference from
/// OpenCV, on purpose: a grey or RGB image's tRNS colour key is transparent,
/// as the PNG spec says (OpenCV drops it; a scene layer saved that way lost
/// its cut-out).
DecodeReport decode_png(const std::uint8_t* data, std::size_t size, const DecodeLimits& limits,
                        DecodedPixels& out) noexcept;

/// JPEG bytes of packed pixels (quality 1..100). Empty when libjpeg fails.
std::vector<std::uint8_t> encode_jpeg(const std::uint8_t* pixels, int width, int height, PixelLayout layout,
                                      int quality) noexcept;

/// PNG bytes (RGBA, 8 bits a channel, zlib level 1: a screenshot is encoded
/// on the daemon's loop). Empty when libpng fails or the image is empty.
std::vector<std::uint8_t> encode_png_rgba(const std::uint8_t* rgba, int width, int height) noexcept;

}  // namespace lippmann::formats
