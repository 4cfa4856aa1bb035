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

}  // namespace

bool decode_mjpeg(const std::uint8_t* data, std::size_t size, DecodedImage& out, std::string& error, int expected_width,
                  int expected_height) {
  jpeg_decompress_struct info{};
  ErrorManager err{};
  info.err = jpeg_std_error(&err.base);
  err.base.error_exit = on_error;
  err.base.emit_message = on_message;
  if (setjmp(err.jump)) {
    error = err.message;
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
  if (jpeg_read_header(&info, TRUE) != JPEG_HEADER_OK) {
    jpeg_destroy_decompress(&info);
    error = "no JPEG header";
    return false;
  }
  // The header is the sender's word: a 232-byte frame can claim 32776 x 2179
  // (204 MB decoded) or 65500 x 65500 (12.9 GB). Checked before
  // jpeg_start_decompress and the output buffer allocate for it.
  // No std::string lives across a libjpeg call: its error exit longjmps
  // here, past any destructor (the messages are made only on the way out).
  const JDIMENSION w = info.image_width, h = info.image_height;
  if (expected_width > 0 && expected_height > 0) {
    if (w != JDIMENSION(expected_width) || h != JDIMENSION(expected_height)) {
      jpeg_destroy_decompress(&info);
      error = "JPEG header says " + size_text(w, h) + ", the format is " + std::to_string(expected_width) + "x" +
              std::to_string(expected_height);
      return false;
    }
  } else if (w > JDIMENSION(kMaxMjpegSide) || h > JDIMENSION(kMaxMjpegSide) || std::uint64_t(w) * h > kMaxMjpegPixels) {
    jpeg_destroy_decompress(&info);
    error = "JPEG header says " + size_text(w, h) + ", more than the limit of " + std::to_string(kMaxMjpegSide) +
            " a side and " + std::to_string(kMaxMjpegPixels) + " pixels";
    return false;
  }
  info.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&info);
  out.width = static_cast<int>(info.output_width);
  out.height = static_cast<int>(info.output_height);
  const std::size_t row = static_cast<std::size_t>(out.width) * 3;
  const std::size_t bytes = row * static_cast<std::size_t>(out.height);
  try {
    out.bgr.resize(bytes);
  } catch (const std::exception& e) {  // std::bad_alloc, std::length_error: a rejected frame, not a crash
    jpeg_destroy_decompress(&info);
    out = DecodedImage{};
    error =
        "cannot allocate " + std::to_string(bytes) + " bytes for a " + size_text(w, h) + " frame (" + e.what() + ")";
    return false;
  }
  while (info.output_scanline < info.output_height) {
    JSAMPROW p = out.bgr.data() + row * info.output_scanline;
    jpeg_read_scanlines(&info, &p, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return true;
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
