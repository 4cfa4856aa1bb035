// The GPIO buttons in a build without libgpiod (LIPPMANN_WITH_GPIOD=OFF,
// docs/architecture.md "Optional features"): gpio_buttons.h and the GPIO
// listing, where opening buttons fails as a missing chip does and names the
// option, and no chip is listed.

#include "common/build_features.h"
#include "drivers/device_error.h"
#include "drivers/device_inventory.h"
#include "drivers/gpio_buttons.h"

namespace lippmann::drivers {

struct GpioButtons::Lines {};

GpioButtons::GpioButtons(const GpioButtonsConfig& /*config*/) {
  throw DeviceError(common::kGpiod.what, common::none_built(common::kGpiod));
}

GpioButtons::~GpioButtons() = default;

// NOLINTBEGIN(readability-convert-member-functions-to-static): the header's members, without buttons to read

std::vector<ButtonEvent> GpioButtons::read() {
  return {};
}

std::vector<unsigned> GpioButtons::offsets() const {
  return {};
}

// NOLINTEND(readability-convert-member-functions-to-static)

std::vector<GpioChipInfo> list_gpio_chips() {
  return {};
}

}  // namespace lippmann::drivers
