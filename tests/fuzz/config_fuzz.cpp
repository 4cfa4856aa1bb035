// The daemon's configuration loader (service/daemon/config): load_config on
// one file (no drop-in directory), then the reload plan against the defaults.

#include "formats/errors.h"
#include "service/daemon/config.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lippmann::fuzz::write_input("lippmann.toml", data, size);
  try {
    const lippmann::daemon::DaemonConfig c = lippmann::daemon::load_config(file, true);
    static_cast<void>(lippmann::daemon::plan_reload(lippmann::daemon::default_config(), c, false));
    static_cast<void>(lippmann::daemon::buttons_config(c.buttons));
  } catch (const lippmann::formats::InputError&) {
  }
  return 0;
}
