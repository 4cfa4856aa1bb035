#include "service/daemon/build_info.h"

#include "common/build_features.h"
#include "service/daemon/config.h"

#if !defined(LIPPMANN_VERSION)
#error "LIPPMANN_VERSION comes from CMake's project() version"
#endif

namespace lippmann::daemon {

nlohmann::json build_report() {
  nlohmann::json features = nlohmann::json::object();
  for (const common::BuildFeature& f : common::kBuildFeatures) features[f.key] = f.built;
  return {{"version", LIPPMANN_VERSION}, {"features", features}, {"test_hooks", test_hooks_built()}};
}

std::string build_summary() {
  std::string with, without;
  auto add = [](std::string& list, const char* name) { list += (list.empty() ? "" : ", ") + std::string(name); };
  for (const common::BuildFeature& f : common::kBuildFeatures) add(f.built ? with : without, f.key);
  if (test_hooks_built()) add(with, "test hooks");
  std::string s = std::string("lippmannd ") + LIPPMANN_VERSION + " (" + with;
  if (!without.empty()) s += (with.empty() ? "without " : "; without ") + without;
  return s + ")";
}

}  // namespace lippmann::daemon
