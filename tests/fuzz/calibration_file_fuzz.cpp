// The calibration loader (formats/calibration_file): read_calibration, and
// what the daemon does at start (load_calibration_or_default, which must
// never throw), then the text a loaded calibration would be saved as.

#include <string>

#include "formats/calibration_file.h"
#include "formats/errors.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lippmann::fuzz::write_input("calibration.toml", data, size);
  try {
    const lippmann::formats::Calibration c = lippmann::formats::read_calibration(file);
    static_cast<void>(lippmann::formats::calibration_text(c));
  } catch (const lippmann::formats::InputError&) {
  }
  std::string warning;
  const lippmann::formats::Calibration c = lippmann::formats::load_calibration_or_default(file, warning);
  static_cast<void>(lippmann::formats::skin_with_calibration({}, c));
  return 0;
}
