#pragma once
// The configuration's keys, declared once (as systemd-timesyncd's gperf
// table: section.key -> parser, field). Each row names a key, the field it
// fills, the kind of value it holds (config_values.h: how it is read, checked
// and printed) and one line of documentation; its default is the field's in
// a default-constructed DaemonConfig. The table drives the reading of a file
// (unknown keys refused), lippmannd --print-config and docs/daemon.md's table
// (lippmannd --config-keys-markdown). Checks across keys come after the
// reading (config.cpp).

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "formats/toml_reader.h"
#include "service/daemon/config.h"

namespace lippmann::daemon {

/// One key of a section.
struct ConfigKey {
  std::string name;     ///< within its section
  std::string accepts;  ///< what the value may be, in words
  std::string doc;      ///< what it means, one line
  /// Reads the key, when the table has it, into the configuration.
  std::function<void(formats::TomlReader&, DaemonConfig&)> read;
  /// The value as TOML; nothing when it is unset.
  std::function<std::optional<std::string>(const DaemonConfig&)> print;
};

/// A section's keys and their values as TOML (nothing: unset), in order.
using PrintedKeys = std::vector<std::pair<std::string, std::optional<std::string>>>;

/// A section whose keys another module reads and checks ([display]:
/// formats::read_display, [limits]: formats::read_scene_limits): read whole,
/// printed whole, one row in the documentation.
struct DelegatedSection {
  std::string accepts, doc;
  std::string unset;  ///< what an unset section means ("each scene's own"); empty: never unset
  std::function<void(formats::TomlReader&, DaemonConfig&)> read;
  /// Nothing when the section is unset.
  std::function<std::optional<PrintedKeys>(const DaemonConfig&)> print;
};

struct ConfigSection {
  std::string name;
  std::vector<ConfigKey> keys = {};
  std::optional<DelegatedSection> delegated = {};
  /// Test hooks: a build without them (LIPPMANN_TEST_HOOKS=OFF) refuses any
  /// value here but the default.
  bool test_only = false;
};

/// Every section, in the order they are read, printed and documented.
const std::vector<ConfigSection>& config_schema();

/// Reads every section of the file's top table over `config` and refuses
/// keys and tables the schema does not have. `test_hooks`: whether [test]
/// may set anything but its defaults (test_hooks_built(), but for the tests).
void read_config_sections(formats::TomlReader& top, DaemonConfig& config, bool test_hooks);

/// The value of section.key as print_config prints it; "" when unset.
std::string printed_value(const DaemonConfig& config, std::string_view section, std::string_view key);

/// The configuration as TOML, every key with its value (unset ones as
/// comments): read back, it gives the same configuration.
std::string print_config(const DaemonConfig& config);

/// docs/daemon.md's table of the keys: | key | values | default | meaning |.
std::string config_keys_markdown();

}  // namespace lippmann::daemon
