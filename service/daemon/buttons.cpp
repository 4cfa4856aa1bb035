#include "service/daemon/buttons.h"

#include "drivers/gpio_buttons.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

Buttons::Buttons(EventLoop& loop, PressHandler on_press) : loop_(loop), on_press_(std::move(on_press)) {}

Buttons::~Buttons() = default;

void Buttons::open(const ButtonsConfig& config) {
  config_ = config;
  if (config_.chip.empty()) return;
  try {
    auto b = std::make_unique<drivers::GpioButtons>(buttons_config(config_));
    watch_ = loop_.add_fd(b->poll_fd(), [this] { on_events(); });
    buttons_ = std::move(b);
    log_info("buttons on " + buttons_->chip_name());
  } catch (const std::exception& e) {
    log_warning(std::string("running without buttons: ") + e.what());
  }
}

void Buttons::device_added(const std::string& what) {
  if (buttons_ || config_.chip.empty()) return;
  log_info("device added (" + what + "): opening the buttons");
  open(config_);
}

void Buttons::on_events() {
  for (const drivers::ButtonEvent& e : buttons_->read()) on_press_(e.name, e.press);
}

}  // namespace lippmann::daemon
