// A build without libgpiod (LIPPMANN_WITH_GPIOD=OFF): opening buttons fails
// and says so, no GPIO chip is listed (`lippmann devices` says why), and a
// daemon configured with buttons runs without them, with a warning, as it does
// when the chip is missing.

#include <gtest/gtest.h>

#include <csignal>
#include <string>

#include "drivers/device_error.h"
#include "drivers/device_inventory.h"
#include "drivers/gpio_buttons.h"
#include "tests/common/run_command.h"
#include "tests/daemon/daemon_process.h"

namespace lippmann::test {
namespace {

using nlohmann::json;

const std::string kNone = "libgpiod: this build has none (LIPPMANN_WITH_GPIOD=OFF)";

TEST(WithoutGpiod, ButtonsDoNotOpenAndSayWhy) {
  drivers::GpioButtonsConfig config;
  config.chip = "gpiochip0";
  config.buttons = {{"next_scene", "0"}};
  try {
    const drivers::GpioButtons buttons(config);
    FAIL() << "buttons in a build without libgpiod";
  } catch (const drivers::DeviceError& e) {
    EXPECT_EQ(e.what(), kNone);
  }
}

TEST(WithoutGpiod, NoChipIsListedAndDevicesSaysWhy) {
  EXPECT_TRUE(drivers::list_gpio_chips().empty());
  const CommandResult r = run_command(std::string(LIPPMANN_BIN) + " devices --no-libcamera");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("GPIO chips:\n  (none: " + kNone + ")\n"), std::string::npos) << r.out;
}

TEST(WithoutGpiod, ADaemonWithButtonsRunsWithoutThemAndWarns) {
  daemon::test::DaemonProcess d("without_gpiod");
  d.write_config(d.config_text("[buttons]\nchip = \"gpiochip0\"\nnext_scene_line = \"0\"\n"));
  d.start({"--simulate"});
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_TRUE(s["degraded"].is_null()) << s["degraded"];  // buttons are not the appliance's to miss
  EXPECT_NE(d.log().find("<4>lippmannd: running without buttons: " + kNone), std::string::npos) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

}  // namespace
}  // namespace lippmann::test
