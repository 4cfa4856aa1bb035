#pragma once
// Image files <-> render::ImageRGBA8 (PNG and JPEG through OpenCV's codecs).

#include <cstdint>
#include <filesystem>
#include <vector>

#include "render/image.h"
#include "vision/image.h"

namespace lippmann::formats {

/// Loads PNG/JPEG (any depth, grey, RGB or RGBA) as RGBA8. Throws InputError
/// naming the file when it is missing or cannot be decoded.
render::ImageRGBA8 load_image(const std::filesystem::path& file);

/// The same as BGR8 for vision and synth (a wall photo, a camera frame read
/// back): load_image's pixels in B, G, R order, alpha dropped. Same errors.
vision::BgrImage load_bgr_image(const std::filesystem::path& file);

/// Writes PNG (by extension .png: the bytes of encode_png) or JPEG (.jpg/.jpeg).
/// Throws std::runtime_error.
void save_image(const std::filesystem::path& file, const render::ImageRGBA8& image);

/// The PNG file's bytes for the image (RGBA, 8 bits a channel), in memory:
/// what save_image writes to a .png, for a screenshot sent over a socket.
/// Throws std::runtime_error when the codec fails, cv::Exception for an empty image.
std::vector<std::uint8_t> encode_png(const render::ImageRGBA8& image);

}  // namespace lippmann::formats
