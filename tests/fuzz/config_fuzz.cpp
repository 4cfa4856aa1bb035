// The daemon's configuration loader (service/daemon/config): load_config on
// one file (no drop-in directory), then the reload plan against the defaults,
// and what print_config writes of an accepted file read back as the same.

#include <cstdlib>
#include <string>

#include "formats/errors.h"
#include "service/daemon/config.h"
#include "service/daemon/config_schema.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

// print_config's text of `c`, read back, prints the same; anything else aborts.
void print_reads_back(const lippmann::daemon::DaemonConfig& c) {
  using namespace lippmann::daemon;
  const std::string printed = print_config(c);
  const auto file = lippmann::fuzz::write_input("printed.toml", reinterpret_cast<const std::uint8_t*>(printed.data()),
                                                printed.size());
  try {
    DaemonConfig back = load_config(file, true);
    back.files = c.files;
    if (print_config(back) != printed) std::abort();
  } catch (const lippmann::formats::InputError&) {
    std::abort();  // an accepted configuration printed as one that is not
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lippmann::fuzz::write_input("lippmann.toml", data, size);
  try {
    const lippmann::daemon::DaemonConfig c = lippmann::daemon::load_config(file, true);
    static_cast<void>(lippmann::daemon::plan_reload(lippmann::daemon::default_config(), c, false));
    static_cast<void>(lippmann::daemon::buttons_config(c.buttons));
    print_reads_back(c);
  } catch (const lippmann::formats::InputError&) {
  }
  return 0;
}
