// Image loading (formats/image_io): load_image and load_bgr_image on the
// bytes as a file (PNG, JPEG or whatever OpenCV recognises).

#include "formats/errors.h"
#include "formats/image_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lippmann::fuzz::write_input("image", data, size);
  try {
    const lippmann::render::ImageRGBA8 img = lippmann::formats::load_image(file);
    static_cast<void>(img);
  } catch (const lippmann::formats::InputError&) {
  }
  try {
    static_cast<void>(lippmann::formats::load_bgr_image(file));
  } catch (const lippmann::formats::InputError&) {
  }
  return 0;
}
