// A build without libcamera (LIPPMANN_WITH_LIBCAMERA=OFF): the driver's
// stand-in says so, `lippmann devices` shows it in place of the cameras, and
// a daemon asked for libcamera cameras runs degraded with that reason, as it
// does when the cameras are missing.

#include <gtest/gtest.h>

#include <csignal>
#include <string>

#include "drivers/device_error.h"
#include "drivers/device_inventory.h"
#include "drivers/libcamera_camera.h"
#include "tests/common/run_command.h"
#include "tests/daemon/daemon_process.h"

namespace lippmann::test {
namespace {

using nlohmann::json;

const std::string kNone = "libcamera: this build has none (LIPPMANN_WITH_LIBCAMERA=OFF)";

TEST(WithoutLibcamera, TheCameraManagerDoesNotStartAndSaysWhy) {
  try {
    const drivers::LibcameraManager manager;
    FAIL() << "a camera manager in a build without libcamera";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.what(), kNone);
    EXPECT_EQ(e.device(), "libcamera");
  }
}

TEST(WithoutLibcamera, TheListingHasANoteInPlaceOfCameras) {
  const std::vector<drivers::CameraInfo> cameras = drivers::list_libcamera_cameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].interface, "libcamera");
  EXPECT_TRUE(cameras[0].id.empty()) << cameras[0].id;
  EXPECT_EQ(cameras[0].error, kNone);
  const CommandResult r = run_command(std::string(LIPPMANN_BIN) + " devices");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("libcamera cameras:\n  (libcamera)\n    error: " + kNone), std::string::npos) << r.out;
}

TEST(WithoutLibcamera, ADaemonAskedForLibcameraIsDegradedWithTheReason) {
  daemon::test::DaemonProcess d("without_libcamera");
  d.write_config(d.config_text("[cameras]\nsource = \"libcamera\"\n[retry]\ninitial_s = 0.2\nmax_s = 0.8\n"));
  d.start({"--output-dir", (d.dir() / "out").string()});
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3; }, 20);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["state"], "degraded");
  EXPECT_NE(s["degraded"].get<std::string>().find(kNone), std::string::npos) << s["degraded"];
  EXPECT_TRUE(s["cameras"].is_null());
  EXPECT_NE(d.log().find("<4>lippmannd: cameras unavailable (" + kNone + "); retrying"), std::string::npos) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

}  // namespace
}  // namespace lippmann::test
