#include <gpiod.hpp>

#include "drivers/device_inventory.h"

namespace lippmann::drivers {

std::vector<GpioChipInfo> list_gpio_chips() {
  std::vector<GpioChipInfo> out;
  try {
    for (const auto& chip : gpiod::make_chip_iter()) {
      GpioChipInfo info{chip.name(), chip.label(), {}};
      for (const auto& line : gpiod::line_iter(chip)) {
        info.lines.push_back({line.offset(), line.name(), line.consumer(),
                              line.direction() == gpiod::line::DIRECTION_OUTPUT,
                              line.active_state() == gpiod::line::ACTIVE_LOW, line.is_used()});
      }
      out.push_back(std::move(info));
    }
  } catch (const std::exception&) {
    // No /dev/gpiochip* readable: no chips to list.
  }
  return out;
}

}  // namespace lippmann::drivers
