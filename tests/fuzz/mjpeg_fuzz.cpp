// The MJPEG decoder (drivers/mjpeg_decoder): decode_mjpeg on one frame as a
// camera would deliver it. It must return false on anything it cannot
// decode, never throw or crash.

#include <string>

#include "drivers/mjpeg_decoder.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lippmann::drivers::DecodedImage out;
  std::string error;
  if (lippmann::drivers::decode_mjpeg(data, size, out, error) &&
      out.bgr.size() != std::size_t(out.width) * std::size_t(out.height) * 3)
    __builtin_trap();  // a decoded image must be whole
  return 0;
}
