#pragma once
// What this lippmannd was built with: its version, the optional libraries
// (common/build_features.h: CMake's LIPPMANN_WITH_*) and the test hooks, for
// status.build, --version and the log's first line. The one source of the
// daemon that is compiled with the options as definitions.

#include <nlohmann/json.hpp>
#include <string>

namespace lippmann::daemon {

/// {"version": "0.1.0", "features": {"libcamera": true, "gpu": true, "gpiod": true}, "test_hooks": false}
nlohmann::json build_report();

/// "lippmannd 0.1.0 (libcamera, gpu, gpiod)"; what was left out after
/// "without": "lippmannd 0.1.0 (gpiod, test hooks; without libcamera, gpu)".
std::string build_summary();

}  // namespace lippmann::daemon
