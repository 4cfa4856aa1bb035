#pragma once
// Image files <-> render::ImageRGBA8 (PNG and JPEG through libpng and
// libjpeg-turbo: formats/codecs.h).
// A file is checked against ImageLimits before it is decoded: its size, then
// the width and height its header declares (a decoder allocates whatever the
// header says, 3.6 GB for a 1 MB PNG of 30000 x 30000 pixels).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/image.h"
#include "formats/limits.h"
#include "render/image.h"

namespace lippmann::formats {

/// What a PNG (IHDR) or JPEG (the first SOF marker) header declares.
struct ImageHeader {
  const char* format = "";  ///< "PNG" or "JPEG"
  std::uint32_t width = 0, height = 0;
};

/// Parses the header at the start of a file's bytes (a few dozen bytes for a
/// PNG; a JPEG's markers up to its frame header). Nothing, with `why` set,
/// when the bytes are neither format or the header is cut short or invalid.
std::optional<ImageHeader> parse_image_header(const std::uint8_t* data, std::size_t size, std::string& why);

/// Checks a header against the limits: InputError naming `file`, the size
/// found and the limit it exceeds.
void check_image_header(const std::filesystem::path& file, const ImageHeader& header, const ImageLimits& limits);

/// Loads PNG/JPEG (any depth, grey, RGB or RGBA) as RGBA8. Throws InputError
/// naming the file when it is missing, cannot be decoded or exceeds `limits`
/// (file size first, then the header's width and height, before decoding).
render::ImageRGBA8 load_image(const std::filesystem::path& file, const ImageLimits& limits = {});

/// The width and height `file` declares, checked as load_image checks them,
/// without decoding it. Same errors.
ImageHeader probe_image(const std::filesystem::path& file, const ImageLimits& limits = {});

/// The same as BGR8 for vision and synth (a wall photo, a camera frame read
/// back): load_image's pixels in B, G, R order, alpha dropped. Same errors.
common::BgrImage load_bgr_image(const std::filesystem::path& file, const ImageLimits& limits = {});

/// The file's bytes, after checking that it exists and that its size is
/// within limits.max_file_bytes. InputError naming the file.
std::vector<std::uint8_t> read_image_file(const std::filesystem::path& file, const ImageLimits& limits = {});

/// load_image on bytes read by read_image_file: the file that was checked is
/// the one decoded, even if it is replaced meanwhile. Same errors.
render::ImageRGBA8 decode_image(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes,
                                const ImageLimits& limits = {});

/// The image in B, G, R order, alpha dropped.
common::BgrImage bgr_of(const render::ImageRGBA8& rgba);

/// Writes PNG (by extension .png: the bytes of encode_png) or JPEG (.jpg/.jpeg,
/// quality 95), any case. Throws std::runtime_error naming the file (another
/// extension, a failed codec, a failed write).
void save_image(const std::filesystem::path& file, const render::ImageRGBA8& image);

/// The PNG file's bytes for the image (RGBA, 8 bits a channel), in memory:
/// what save_image writes to a .png, for a screenshot sent over a socket.
/// Throws std::runtime_error when the codec fails or the image is empty.
std::vector<std::uint8_t> encode_png(const render::ImageRGBA8& image);

}  // namespace lippmann::formats
