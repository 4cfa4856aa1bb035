// The rig loader (formats/rig_file): the whole file, as lippmannd and the
// tools read it. Its only input is a path: the bytes go to a tmpfs file.

#include "formats/errors.h"
#include "formats/rig_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lippmann::fuzz::write_input("rig.toml", data, size);
  try {
    const lippmann::formats::RigFile r = lippmann::formats::load_rig_file(file);
    static_cast<void>(lippmann::formats::rig_file_text(r.rig, "", &r.tracker));
  } catch (const lippmann::formats::InputError&) {
  }
  return 0;
}
