#include "formats/image_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "common/errno_text.h"
#include "formats/codecs.h"
#include "formats/errors.h"

namespace lippmann::formats {

namespace {

std::uint32_t be16(const std::uint8_t* p) {
  return std::uint32_t(p[0]) << 8 | std::uint32_t(p[1]);
}
std::uint32_t be32(const std::uint8_t* p) {
  return be16(p) << 16 | be16(p + 2);
}

// The header, or nothing with `why` set; `cut` tells a header that the bytes
// end inside of (more bytes may complete it) from one that is wrong.
std::optional<ImageHeader> parse_header(const std::uint8_t* d, std::size_t n, std::string& why, bool& cut) {
  cut = false;
  static constexpr std::uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 8 && std::memcmp(d, kPng, 8) == 0) {
    // The IHDR chunk must come first: length 13, "IHDR", width, height.
    if (n < 24) {
      cut = true;
      why = "PNG ends before its IHDR header";
      return std::nullopt;
    }
    if (be32(d + 8) != 13 || std::memcmp(d + 12, "IHDR", 4) != 0) {
      why = "PNG does not start with an IHDR chunk";
      return std::nullopt;
    }
    ImageHeader h{"PNG", be32(d + 16), be32(d + 20)};
    // PNG allows 1..2^31-1; libpng refuses the rest, and so do we.
    if (h.width == 0 || h.height == 0 || h.width > 0x7fffffffU || h.height > 0x7fffffffU) {
      why = "PNG header declares an invalid size";
      return std::nullopt;
    }
    return h;
  }
  if (n >= 3 && d[0] == 0xff && d[1] == 0xd8 && d[2] == 0xff) {
    // Walk the markers as libjpeg does (bytes between segments skipped, fill
    // bytes 0xFF allowed) up to the first frame header, which holds the size
    // libjpeg allocates for.
    std::size_t i = 2;
    for (;;) {
      while (i < n && d[i] != 0xff) ++i;
      while (i < n && d[i] == 0xff) ++i;
      if (i >= n) break;
      const std::uint8_t m = d[i++];
      if (m == 0x01 || (m >= 0xd0 && m <= 0xd8)) continue;  // no length: TEM, RSTn, SOI
      if (m == 0xd9 || m == 0xda) {
        why = "JPEG has no frame header (SOF) before its image data";
        return std::nullopt;
      }
      if (i + 2 > n) break;
      const std::uint32_t len = be16(d + i);
      if (len < 2) {
        why = "JPEG marker with an invalid length";
        return std::nullopt;
      }
      const bool sof = m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc;
      if (sof) {
        // length, precision, height, width
        if (i + 7 > n) break;
        ImageHeader h{"JPEG", be16(d + i + 5), be16(d + i + 3)};
        if (h.width == 0 || h.height == 0) {
          why = "JPEG frame header declares an empty image";
          return std::nullopt;
        }
        return h;
      }
      i += len;
    }
    cut = true;
    why = "JPEG ends before its frame header (SOF)";
    return std::nullopt;
  }
  why = "not a PNG or JPEG file";
  return std::nullopt;
}

std::string mib(std::uint64_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}

// The file's bytes, at most `prefix` of them (0: all), after checking that
// it exists and its size is within the limit.
std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file, const ImageLimits& limits, std::size_t prefix,
                                     std::uint64_t& file_size) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(name + ": image file not found");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name + ": cannot open the image file");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw InputError(name + ": cannot read the image file");
  file_size = std::uint64_t(end);
  if (file_size > limits.max_file_bytes)
    throw InputError(name + ": " + std::to_string(file_size) + " bytes, more than the limit of " +
                     std::to_string(limits.max_file_bytes) + " bytes (" + mib(limits.max_file_bytes) +
                     ") for an image file");
  const std::uint64_t want = prefix ? std::min<std::uint64_t>(prefix, file_size) : file_size;
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(want));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
  bytes.resize(std::size_t(in.gcount()));
  return bytes;
}

ImageHeader checked_header(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes,
                           const ImageLimits& limits) {
  std::string why;
  bool cut = false;
  const auto h = parse_header(bytes.data(), bytes.size(), why, cut);
  if (!h) throw InputError(file.string() + ": not a readable PNG or JPEG image (" + why + ")");
  check_image_header(file, *h, limits);
  return *h;
}

}  // namespace

std::optional<ImageHeader> parse_image_header(const std::uint8_t* data, std::size_t size, std::string& why) {
  bool cut = false;
  return parse_header(data, size, why, cut);
}

void check_image_header(const std::filesystem::path& file, const ImageHeader& h, const ImageLimits& limits) {
  const std::string size =
      std::string(h.format) + " of " + std::to_string(h.width) + " x " + std::to_string(h.height) + " pixels";
  if (h.width > std::uint32_t(limits.max_side_px) || h.height > std::uint32_t(limits.max_side_px))
    throw InputError(file.string() + ": " + size + ", more than the limit of " + std::to_string(limits.max_side_px) +
                     " pixels a side");
  const std::uint64_t pixels = std::uint64_t(h.width) * h.height;
  if (pixels > limits.max_pixels)
    throw InputError(file.string() + ": " + size + " (" + std::to_string(pixels) + "), more than the limit of " +
                     std::to_string(limits.max_pixels) + " pixels");
}

ImageHeader probe_image(const std::filesystem::path& file, const ImageLimits& limits) {
  // A PNG's size is in its first 24 bytes, a JPEG's after its APPn segments
  // (EXIF, ICC profile): 256 KiB holds those in any camera's file; a header
  // past them costs reading the whole file, as decoding would.
  constexpr std::size_t kPrefix = std::size_t(256) << 10;
  std::uint64_t file_size = 0;
  std::vector<std::uint8_t> bytes = read_bytes(file, limits, kPrefix, file_size);
  std::string why;
  bool cut = false;
  if (!parse_header(bytes.data(), bytes.size(), why, cut) && cut && file_size > bytes.size())
    bytes = read_bytes(file, limits, 0, file_size);
  return checked_header(file, bytes, limits);
}

render::ImageRGBA8 decode_image(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes,
                                const ImageLimits& limits) {
  const ImageHeader h = checked_header(file, bytes, limits);
  // The decoder checks its own reading of the header against the one checked
  // here: a file whose markers parse_header and libjpeg walk differently is
  // refused before anything is allocated for it.
  const DecodeLimits exactly{.expected_width = int(h.width), .expected_height = int(h.height)};
  DecodedPixels px;
  const bool png = std::strcmp(h.format, "PNG") == 0;
  const DecodeReport r = png ? decode_png(bytes.data(), bytes.size(), exactly, px)
                             : decode_jpeg(bytes.data(), bytes.size(), PixelLayout::rgba, exactly, px);
  const std::string what = std::string("not a readable ") + h.format + " image";
  switch (r.status) {
    case DecodeStatus::decoded:
      break;
    case DecodeStatus::failed:
      throw InputError(file.string() + ": " + what + " (" + r.detail + ")");
    case DecodeStatus::unexpected_size:
    case DecodeStatus::over_limit:
      throw InputError(file.string() + ": decoded to " + std::to_string(r.width) + " x " + std::to_string(r.height) +
                       " pixels, its header says " + std::to_string(h.width) + " x " + std::to_string(h.height));
    case DecodeStatus::no_memory:
      throw InputError(file.string() + ": cannot allocate " + std::to_string(r.bytes) + " bytes for its pixels (" +
                       r.detail + ")");
  }
  render::ImageRGBA8 out;
  out.width = px.width;
  out.height = px.height;
  out.pixels = std::move(px.pixels);
  return out;
}

common::BgrImage bgr_of(const render::ImageRGBA8& rgba) {
  common::BgrImage out(rgba.width, rgba.height);
  for (int r = 0; r < rgba.height; ++r)
    for (int c = 0; c < rgba.width; ++c) {
      const std::uint8_t* s = rgba.at(c, r);
      std::uint8_t* d = out.at(c, r);
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
    }
  return out;
}

std::vector<std::uint8_t> read_image_file(const std::filesystem::path& file, const ImageLimits& limits) {
  std::uint64_t file_size = 0;
  return read_bytes(file, limits, 0, file_size);
}

render::ImageRGBA8 load_image(const std::filesystem::path& file, const ImageLimits& limits) {
  return decode_image(file, read_image_file(file, limits), limits);
}

namespace {

// The image in the codec a file extension names (".png", ".jpg", ".jpeg",
// any case); empty when the codec fails.
std::vector<std::uint8_t> encode(const render::ImageRGBA8& image, std::string extension) {
  for (char& c : extension) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".png") return encode_png_rgba(image.pixels.data(), image.width, image.height);
  if (extension == ".jpg" || extension == ".jpeg")
    return encode_jpeg(image.pixels.data(), image.width, image.height, PixelLayout::rgba, 95);
  throw std::runtime_error("cannot write \"" + extension + "\" images (.png, .jpg or .jpeg)");
}

}  // namespace

std::vector<std::uint8_t> encode_png(const render::ImageRGBA8& image) {
  std::vector<std::uint8_t> bytes = encode(image, ".png");
  if (bytes.empty()) throw std::runtime_error("cannot encode the image as PNG");
  return bytes;
}

void save_image(const std::filesystem::path& file, const render::ImageRGBA8& image) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = encode(image, file.extension().string());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  if (bytes.empty()) throw std::runtime_error(file.string() + ": cannot write image: the codec failed");
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(file.string() + ": cannot write image: " + errno_text(errno));
  // A write that fails part way (a full disk) leaves no file behind: a
  // truncated or empty PNG would pass for a frame.
  const char* p = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  int error = 0;
  while (left > 0 && error == 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : ENOSPC;
      break;
    }
    p += n;
    left -= std::size_t(n);
  }
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(file.c_str());
    throw std::runtime_error(file.string() + ": cannot write image: " + errno_text(error));
  }
}

common::BgrImage load_bgr_image(const std::filesystem::path& file, const ImageLimits& limits) {
  return bgr_of(load_image(file, limits));
}

}  // namespace lippmann::formats
