#include "formats/codecs.h"

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>
#include <png.h>
#include <zlib.h>

namespace lippmann::formats {

// Both libraries' fatal errors longjmp back into the function that set the
// jump, past any destructor: nothing with one is made between a setjmp and
// the end of its function (the caller owns the pixel buffer), and messages
// are copied into fixed arrays, not std::strings.

namespace {

DecodeStatus check_size(const DecodeLimits& l, std::uint32_t w, std::uint32_t h) {
  if (l.expected_width > 0 && l.expected_height > 0)
    return w == std::uint32_t(l.expected_width) && h == std::uint32_t(l.expected_height)
               ? DecodeStatus::decoded
               : DecodeStatus::unexpected_size;
  if (w > l.max_side || h > l.max_side || std::uint64_t(w) * h > l.max_pixels) return DecodeStatus::over_limit;
  return DecodeStatus::decoded;
}

// out.pixels sized for `bytes` (a buffer of that size already is reused as
// it is), or the report says why not (an allocation that fails is a refused
// image, not a crash).
bool allocate(DecodedPixels& out, std::size_t bytes, DecodeReport& r) noexcept {
  r.bytes = bytes;
  try {
    out.pixels.resize(bytes);
    return true;
  } catch (const std::exception& e) {  // std::bad_alloc, std::length_error
    static_cast<void>(std::snprintf(r.detail, sizeof r.detail, "%s", e.what()));
    r.status = DecodeStatus::no_memory;
    out = DecodedPixels{};
    return false;
  }
}

// ------------------------------------------------------------------ JPEG

struct JpegErrors {
  jpeg_error_mgr base;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void jpeg_on_error(j_common_ptr info) {
  auto* err = reinterpret_cast<JpegErrors*>(info->err);
  (*info->err->format_message)(info, err->message);
  std::longjmp(err->jump, 1);
}

// Corrupt-data warnings (a truncated stream, a bad Huffman code): the image
// is still decoded (the rest filled in), and the warnings are counted.
void jpeg_on_message(j_common_ptr info, int level) {
  if (level < 0) ++info->err->num_warnings;
}

// CMYK (as Adobe writes it, inverted) in place to `layout`, as OpenCV's
// icvCvt_CMYK2BGR: c' = k - (255 - c) k / 256. Forward: each pixel is
// written no further than it was read.
void cmyk_to(PixelLayout layout, std::uint8_t* p, std::size_t pixels) {
  const std::size_t step = layout == PixelLayout::bgr ? 3 : 4;
  for (std::size_t i = 0; i < pixels; ++i) {
    const std::uint8_t* s = p + 4 * i;
    const int k = s[3];
    const auto ink = [k](int v) { return std::uint8_t(k - ((255 - v) * k >> 8)); };
    const std::uint8_t r = ink(s[0]), g = ink(s[1]), b = ink(s[2]);
    std::uint8_t* d = p + step * i;
    if (layout == PixelLayout::bgr) {
      d[0] = b, d[1] = g, d[2] = r;
    } else {
      d[0] = r, d[1] = g, d[2] = b, d[3] = 255;
    }
  }
}

}  // namespace

DecodeReport decode_jpeg(const std::uint8_t* data, std::size_t size, PixelLayout layout, const DecodeLimits& limits,
                         DecodedPixels& out) noexcept {
  DecodeReport r;
  jpeg_decompress_struct info{};
  JpegErrors err{};
  info.err = jpeg_std_error(&err.base);
  err.base.error_exit = jpeg_on_error;
  err.base.emit_message = jpeg_on_message;
  if (setjmp(err.jump)) {
    static_cast<void>(std::snprintf(r.detail, sizeof r.detail, "%s", err.message));
    r.status = DecodeStatus::failed;
    jpeg_destroy_decompress(&info);
    return r;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
  jpeg_read_header(&info, TRUE);  // with an image required: JPEG_HEADER_OK or the error exit
  // The header is the sender's word: a 232-byte frame can claim 32776 x 2179
  // (204 MB decoded). Checked before jpeg_start_decompress and the pixels
  // allocate for it.
  r.width = info.image_width;
  r.height = info.image_height;
  r.status = check_size(limits, r.width, r.height);
  if (r.status != DecodeStatus::decoded) {
    jpeg_destroy_decompress(&info);
    return r;
  }
  const bool cmyk = info.jpeg_color_space == JCS_CMYK || info.jpeg_color_space == JCS_YCCK;
  info.out_color_space = cmyk ? JCS_CMYK : layout == PixelLayout::bgr ? JCS_EXT_BGR : JCS_EXT_RGBA;
  jpeg_start_decompress(&info);
  out.width = int(info.output_width);
  out.height = int(info.output_height);
  const std::size_t pixels = std::size_t(info.output_width) * info.output_height;
  const std::size_t out_bpp = layout == PixelLayout::bgr ? 3 : 4;
  const std::size_t row = std::size_t(info.output_width) * std::size_t(info.output_components);
  if (!allocate(out, row * info.output_height, r)) {
    jpeg_destroy_decompress(&info);
    return r;
  }
  while (info.output_scanline < info.output_height) {
    JSAMPROW p = out.pixels.data() + row * info.output_scanline;
    jpeg_read_scanlines(&info, &p, 1);
  }
  jpeg_finish_decompress(&info);
  r.warnings = int(std::min<long>(err.base.num_warnings, 1 << 30));
  jpeg_destroy_decompress(&info);
  if (cmyk) {
    cmyk_to(layout, out.pixels.data(), pixels);
    out.pixels.resize(pixels * out_bpp);  // shrinks: no allocation
  }
  r.status = DecodeStatus::decoded;
  return r;
}

std::vector<std::uint8_t> encode_jpeg(const std::uint8_t* pixels, int width, int height, PixelLayout layout,
                                      int quality) noexcept {
  std::vector<std::uint8_t> bytes;
  jpeg_compress_struct info{};
  JpegErrors err{};
  info.err = jpeg_std_error(&err.base);
  err.base.error_exit = jpeg_on_error;
  err.base.emit_message = jpeg_on_message;
  unsigned char* buffer = nullptr;
  unsigned long length = 0;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&info);
    std::free(buffer);  // NOLINT(cppcoreguidelines-no-malloc): jpeg_mem_dest's buffer is malloc'd by libjpeg
    return bytes;
  }
  jpeg_create_compress(&info);
  jpeg_mem_dest(&info, &buffer, &length);
  info.image_width = JDIMENSION(width);
  info.image_height = JDIMENSION(height);
  info.input_components = layout == PixelLayout::bgr ? 3 : 4;
  info.in_color_space = layout == PixelLayout::bgr ? JCS_EXT_BGR : JCS_EXT_RGBA;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, quality, TRUE);
  jpeg_start_compress(&info, TRUE);
  const std::size_t row = std::size_t(width) * std::size_t(info.input_components);
  while (info.next_scanline < info.image_height) {
    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-const-cast): libjpeg's row type is not const; it only reads
    JSAMPROW p = const_cast<std::uint8_t*>(pixels) + row * info.next_scanline;
    jpeg_write_scanlines(&info, &p, 1);
  }
  jpeg_finish_compress(&info);
  jpeg_destroy_compress(&info);
  try {
    bytes.assign(buffer, buffer + length);
  } catch (const std::exception&) {
    bytes.clear();
  }
  std::free(buffer);  // NOLINT(cppcoreguidelines-no-malloc): as above
  return bytes;
}

// ------------------------------------------------------------------- PNG

namespace {

struct PngErrors {
  std::jmp_buf jump;
  char message[200];
};

void png_on_error(png_structp png, png_const_charp message) {
  auto* err = static_cast<PngErrors*>(png_get_error_ptr(png));
  static_cast<void>(std::snprintf(err->message, sizeof err->message, "%s", message));
  std::longjmp(err->jump, 1);
}

void png_on_warning(png_structp /*png*/, png_const_charp /*message*/) {}  // e.g. a bad CRC in an ancillary chunk

struct PngSource {
  const std::uint8_t* data;
  std::size_t size, at;
};

void png_read_memory(png_structp png, png_bytep to, std::size_t n) {
  auto* s = static_cast<PngSource*>(png_get_io_ptr(png));
  if (s->size - s->at < n) png_error(png, "PNG data end early");
  std::memcpy(to, s->data + s->at, n);
  s->at += n;
}

// The decoded image, `bpp` bytes a pixel at 8 or 16 bits a sample (1 grey,
// 2 grey + alpha, 3 RGB, 4 RGBA channels), in place to RGBA8. A smaller
// pixel is widened from the last one back, a larger one narrowed from the
// first: each is read before anything is written over it.
void to_rgba8(std::uint8_t* p, std::size_t pixels, int channels, int depth) {
  const std::size_t bpp = std::size_t(channels) * std::size_t(depth / 8);
  const auto convert = [&](std::size_t i) {
    const std::uint8_t* s = p + bpp * i;
    std::uint8_t v[4];
    for (std::size_t c = 0; c < std::size_t(channels); ++c)
      v[c] = depth == 8 ? s[c] : std::uint8_t(((unsigned(s[2 * c]) << 8 | s[2 * c + 1]) + 128) / 257);
    std::uint8_t* d = p + 4 * i;
    if (channels <= 2) {
      const std::uint8_t a = channels == 2 ? v[1] : 255;
      d[0] = d[1] = d[2] = v[0];
      d[3] = a;
    } else {
      d[0] = v[0], d[1] = v[1], d[2] = v[2];
      d[3] = channels == 4 ? v[3] : 255;
    }
  };
  if (bpp <= 4) {
    for (std::size_t i = pixels; i-- > 0;) convert(i);
  } else {
    for (std::size_t i = 0; i < pixels; ++i) convert(i);
  }
}

void png_write_memory(png_structp png, png_bytep data, std::size_t n) {
  auto* bytes = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  bool failed = false;
  try {
    bytes->insert(bytes->end(), data, data + n);
  } catch (const std::exception&) {
    failed = true;
  }
  if (failed) png_error(png, "out of memory");  // outside the handler: it jumps
}

void png_flush_memory(png_structp /*png*/) {}

}  // namespace

DecodeReport decode_png(const std::uint8_t* data, std::size_t size, const DecodeLimits& limits,
                        DecodedPixels& out) noexcept {
  DecodeReport r;
  PngErrors err{};
  PngSource source{data, size, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_on_error, png_on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    static_cast<void>(std::snprintf(r.detail, sizeof r.detail, "libpng cannot start"));
    return r;
  }
  if (setjmp(err.jump)) {
    static_cast<void>(std::snprintf(r.detail, sizeof r.detail, "%s", err.message));
    r.status = DecodeStatus::failed;
    png_destroy_read_struct(&png, &info, nullptr);
    return r;
  }
  png_set_read_fn(png, &source, png_read_memory);
  png_read_info(png, info);
  r.width = png_get_image_width(png, info);
  r.height = png_get_image_height(png, info);
  r.status = check_size(limits, r.width, r.height);
  if (r.status != DecodeStatus::decoded) {
    png_destroy_read_struct(&png, &info, nullptr);
    return r;
  }
  png_set_expand(png);  // palette to RGB, grey below 8 bits to 8, tRNS to alpha
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info);
  const std::size_t rowbytes = png_get_rowbytes(png, info);
  const std::size_t pixels = std::size_t(r.width) * r.height;
  if (channels < 1 || channels > 4 || (depth != 8 && depth != 16) ||
      rowbytes != std::size_t(r.width) * std::size_t(channels * depth / 8))
    png_error(png, "unexpected row layout after expansion");
  // The image at its own depth first, then narrowed in place: room for the larger of the two.
  const auto bpp = std::size_t(channels * depth / 8);
  if (!allocate(out, pixels * (bpp > 4 ? bpp : 4), r)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return r;
  }
  // An interlaced image's passes each fill in part of every row.
  for (int pass = 0; pass < passes; ++pass)
    for (std::uint32_t y = 0; y < r.height; ++y) png_read_row(png, out.pixels.data() + rowbytes * y, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  to_rgba8(out.pixels.data(), pixels, channels, depth);
  out.pixels.resize(pixels * 4);  // shrinks a 16-bit image's buffer: no allocation
  out.width = int(r.width);
  out.height = int(r.height);
  r.bytes = pixels * 4;
  return r;
}

std::vector<std::uint8_t> encode_png_rgba(const std::uint8_t* rgba, int width, int height) noexcept {
  std::vector<std::uint8_t> bytes;
  if (width <= 0 || height <= 0 || !rgba) return bytes;
  PngErrors err{};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_on_error, png_on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return bytes;
  }
  if (setjmp(err.jump)) {
    png_destroy_write_struct(&png, &info);
    bytes.clear();
    return bytes;
  }
  png_set_write_fn(png, &bytes, png_write_memory, png_flush_memory);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Tuned for speed as OpenCV's encoder is by default: the sub filter, zlib
  // level 1, run-length strategy.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, rgba + std::size_t(width) * 4 * std::size_t(y));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return bytes;
}

}  // namespace lippmann::formats
