#include "drivers/mjpeg_decoder.h"

#include <string>

#include "formats/codecs.h"

namespace lippmann::drivers {

namespace {

std::string size_text(std::uint32_t w, std::uint32_t h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

bool decode_mjpeg(const std::uint8_t* data, std::size_t size, DecodedImage& out, std::string& error, int expected_width,
                  int expected_height) {
  const formats::DecodeLimits limits{.expected_width = expected_width,
                                     .expected_height = expected_height,
                                     .max_side = std::uint32_t(kMaxMjpegSide),
                                     .max_pixels = kMaxMjpegPixels};
  // The previous frame's buffer, reused (a frame of the same size allocates nothing).
  formats::DecodedPixels px{.width = out.width, .height = out.height, .pixels = std::move(out.bgr)};
  const formats::DecodeReport r = formats::decode_jpeg(data, size, formats::PixelLayout::bgr, limits, px);
  out.width = px.width;
  out.height = px.height;
  out.bgr = std::move(px.pixels);
  switch (r.status) {
    case formats::DecodeStatus::decoded:
      // A truncated or damaged frame decodes with its missing part filled in
      // grey: a camera's frame like that is refused, not tracked.
      if (r.warnings == 0) return true;
      error = "corrupt JPEG data (" + std::to_string(r.warnings) + " warning" + (r.warnings == 1 ? "" : "s") +
              " from the decoder: a truncated frame?)";
      break;
    case formats::DecodeStatus::failed:
      error = r.detail;
      break;
    case formats::DecodeStatus::unexpected_size:
      error = "JPEG header says " + size_text(r.width, r.height) + ", the format is " + std::to_string(expected_width) +
              "x" + std::to_string(expected_height);
      break;
    case formats::DecodeStatus::over_limit:
      error = "JPEG header says " + size_text(r.width, r.height) + ", more than the limit of " +
              std::to_string(kMaxMjpegSide) + " a side and " + std::to_string(kMaxMjpegPixels) + " pixels";
      break;
    case formats::DecodeStatus::no_memory:
      out = DecodedImage{};
      error = "cannot allocate " + std::to_string(r.bytes) + " bytes for a " + size_text(r.width, r.height) +
              " frame (" + r.detail + ")";
      break;
  }
  return false;
}

std::vector<std::uint8_t> encode_jpeg_bgr(const std::uint8_t* bgr, int width, int height, int quality) {
  return formats::encode_jpeg(bgr, width, height, formats::PixelLayout::bgr, quality);
}

}  // namespace lippmann::drivers
