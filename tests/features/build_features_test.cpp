// What this build says it has (common/build_features.h, the CMake options
// LIPPMANN_WITH_*): lippmannd --version and status.build name each optional
// library as built or not, and the programs link the libraries of those built
// and of no other.

#include "common/build_features.h"

#include <gtest/gtest.h>

#include <csignal>
#include <string>

#include "tests/common/feature_libraries.h"
#include "tests/common/run_command.h"
#include "tests/daemon/daemon_process.h"

namespace lippmann::test {
namespace {

using nlohmann::json;

TEST(BuildFeatures, VersionNamesWhatTheBuildHasAndWhatItHasNot) {
  const CommandResult r = run_command(std::string(LIPPMANND_BIN) + " --version");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(r.out.rfind("lippmannd ", 0), 0u) << r.out;
  const std::size_t without = r.out.find("without ");
  for (const common::BuildFeature& f : common::kBuildFeatures) {
    const std::size_t at = r.out.find(f.key);
    ASSERT_NE(at, std::string::npos) << f.key << " not named: " << r.out;
    EXPECT_EQ(without == std::string::npos || at < without, f.built) << f.key << ": " << r.out;
  }
}

TEST(BuildFeatures, StatusReportsTheBuild) {
  daemon::test::DaemonProcess d("build_features");
  d.write_config(d.config_text(""));
  d.start({"--simulate"});
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  for (const common::BuildFeature& f : common::kBuildFeatures)
    EXPECT_EQ(s["build"]["features"][f.key], f.built) << s["build"];
  EXPECT_EQ(s["build"]["test_hooks"], true) << s["build"];  // the tests' daemons are built with them
  EXPECT_FALSE(s["build"]["version"].get<std::string>().empty()) << s["build"];
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(BuildFeatures, TheProgramsLinkTheLibrariesOfWhatIsBuiltAndNoOthers) {
  for (const char* program : {LIPPMANND_BIN, LIPPMANN_HW_BIN}) {
    const CommandResult r = run_command(std::string("ldd ") + program);
    ASSERT_EQ(r.status, 0) << r.err;
    for (const common::BuildFeature& f : common::kBuildFeatures)
      for (const char* lib : libraries_of(f))
        EXPECT_EQ(r.out.find(std::string(lib) + ".so") != std::string::npos, f.built)
            << program << ", " << lib << " (" << f.option << "):\n"
            << r.out;
  }
}

}  // namespace
}  // namespace lippmann::test
