#include "drivers/mjpeg_decoder.h"

#include <csetjmp>
#include <cstdio>
#include <exception>
#include <string>
// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

namespace lippmann::drivers {

namespace {

// libjpeg reports fatal errors through a callback that must not return:
// jump back to the call site instead of letting it exit the process.
struct ErrorManager {
  jpeg_error_mgr base;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void on_error(j_common_ptr info) {
  auto* err = reinterpret_cast<ErrorManager*>(info->err);
  (*info->err->format_message)(info, err->message);
  std::longjmp(err->jump, 1);
}

void on_message(j_common_ptr /*info*/, int /*level*/) {}  // corrupt-data warnings: the image is still used

std::string size_text(JDIMENSION w, JDIMENSION h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

enum class Outcome { decoded, failed, no_header, unexpected_size, over_limit, no_memory };

// What decode_into saw, for the message decode_mjpeg makes of it.
struct Attempt {
  JDIMENSION width = 0, height = 0;
  std::size_t bytes = 0;
  char detail[JMSG_LENGTH_MAX] = {};  // libjpeg's message, or the allocation failure's
};

// libjpeg's part. Its error exit longjmps back into this function past any
// destructor, so nothing with one is made here (a std::string's temporaries
// are also what GCC's -Wclobbered warns of at -O1): the messages are made by
// decode_mjpeg from the Attempt.
Outcome decode_into(const std::uint8_t* data, std::size_t size, DecodedImage& out, int expected_width,
                    int expected_height, Attempt& a) {
  jpeg_decompress_struct info{};
  ErrorManager err{};
  info.err = jpeg_std_error(&err.base);
  err.base.error_exit = on_error;
  err.base.emit_message = on_message;
  if (setjmp(err.jump)) {
    static_cast<void>(std::snprintf(a.detail, sizeof a.detail, "%s", err.message));
    jpeg_destroy_decompress(&info);
    return Outcome::failed;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
  if (jpeg_read_header(&info, TRUE) != JPEG_HEADER_OK) {
    jpeg_destroy_decompress(&info);
    return Outcome::no_header;
  }
  // The header is the sender's word: a 232-byte frame can claim 32776 x 2179
  // (204 MB decoded) or 65500 x 65500 (12.9 GB). Checked before
  // jpeg_start_decompress and the output buffer allocate for it.
  a.width = info.image_width;
  a.height = info.image_height;
  if (expected_width > 0 && expected_height > 0) {
    if (a.width != JDIMENSION(expected_width) || a.height != JDIMENSION(expected_height)) {
      jpeg_destroy_decompress(&info);
      return Outcome::unexpected_size;
    }
  } else if (a.width > JDIMENSION(kMaxMjpegSide) || a.height > JDIMENSION(kMaxMjpegSide) ||
             std::uint64_t(a.width) * a.height > kMaxMjpegPixels) {
    jpeg_destroy_decompress(&info);
    return Outcome::over_limit;
  }
  info.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&info);
  out.width = static_cast<int>(info.output_width);
  out.height = static_cast<int>(info.output_height);
  const std::size_t row = static_cast<std::size_t>(out.width) * 3;
  a.bytes = row * static_cast<std::size_t>(out.height);
  try {
    out.bgr.resize(a.bytes);
  } catch (const std::exception& e) {  // std::bad_alloc, std::length_error: a rejected frame, not a crash
    static_cast<void>(std::snprintf(a.detail, sizeof a.detail, "%s", e.what()));
    jpeg_destroy_decompress(&info);
    return Outcome::no_memory;
  }
  while (info.output_scanline < info.output_height) {
    JSAMPROW p = out.bgr.data() + row * info.output_scanline;
    jpeg_read_scanlines(&info, &p, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return Outcome::decoded;
}

}  // namespace

bool decode_mjpeg(const std::uint8_t* data, std::size_t size, DecodedImage& out, std::string& error, int expected_width,
                  int expected_height) {
  Attempt a;
  switch (decode_into(data, size, out, expected_width, expected_height, a)) {
    case Outcome::decoded:
      return true;
    case Outcome::failed:
      error = a.detail;
      break;
    case Outcome::no_header:
      error = "no JPEG header";
      break;
    case Outcome::unexpected_size:
      error = "JPEG header says " + size_text(a.width, a.height) + ", the format is " + std::to_string(expected_width) +
              "x" + std::to_string(expected_height);
      break;
    case Outcome::over_limit:
      error = "JPEG header says " + size_text(a.width, a.height) + ", more than the limit of " +
              std::to_string(kMaxMjpegSide) + " a side and " + std::to_string(kMaxMjpegPixels) + " pixels";
      break;
    case Outcome::no_memory:
      out = DecodedImage{};
      error = "cannot allocate " + std::to_string(a.bytes) + " bytes for a " + size_text(a.width, a.height) +
              " frame (" + a.detail + ")";
      break;
  }
  return false;
}

std::vector<std::uint8_t> encode_jpeg_bgr(const std::uint8_t* bgr, int width, int height, int quality) {
  jpeg_compress_struct info{};
  jpeg_error_mgr err{};
  info.err = jpeg_std_error(&err);
  jpeg_create_compress(&info);
  unsigned char* buffer = nullptr;
  unsigned long length = 0;
  jpeg_mem_dest(&info, &buffer, &length);
  info.image_width = static_cast<JDIMENSION>(width);
  info.image_height = static_cast<JDIMENSION>(height);
  info.input_components = 3;
  info.in_color_space = JCS_EXT_BGR;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, quality, TRUE);
  jpeg_start_compress(&info, TRUE);
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  while (info.next_scanline < info.image_height) {
    JSAMPROW p = const_cast<std::uint8_t*>(bgr) + row * info.next_scanline;
    jpeg_write_scanlines(&info, &p, 1);
  }
  jpeg_finish_compress(&info);
  std::vector<std::uint8_t> out(buffer, buffer + length);
  jpeg_destroy_compress(&info);
  free(buffer);
  return out;
}

}  // namespace lippmann::drivers
