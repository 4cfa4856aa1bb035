// The display registration loader (formats/registration_file): a file read
// either gives a registration that render::validate accepts over the default
// display and that reads back the same from its own text, or an InputError.

#include <string>

#include "formats/errors.h"
#include "formats/registration_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace formats = lippmann::formats;
  const auto file = lippmann::fuzz::write_input("display_registration.toml", data, size);
  try {
    const lippmann::render::Registration r = formats::read_registration(file);
    if (!lippmann::render::validate(lippmann::render::registered({}, r)).empty()) __builtin_trap();
    const std::string text = formats::registration_text(r);
    const auto again =
        lippmann::fuzz::write_input("written.toml", reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    if (!(formats::read_registration(again) == r)) __builtin_trap();
  } catch (const formats::InputError&) {
  }
  return 0;
}
