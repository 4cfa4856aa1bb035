#pragma once
// The two GPIO buttons (drivers/gpio_buttons.h) as the daemon keeps them:
// opened as [buttons] says, their presses handed to the owner, opened again
// when a GPIO chip appears after a start without it. A missing chip or line
// is a warning: the appliance runs without buttons (and the control socket
// still does what they do).

#include <functional>
#include <memory>
#include <string>

#include "drivers/press_detector.h"
#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"

namespace lippmann::drivers {
class GpioButtons;
}

namespace lippmann::daemon {

class Buttons {
 public:
  using PressHandler = std::function<void(const std::string& name, const drivers::Press& press)>;
  Buttons(EventLoop& loop, PressHandler on_press);
  ~Buttons();
  Buttons(const Buttons&) = delete;
  Buttons& operator=(const Buttons&) = delete;

  /// Opens the buttons `config` names (none when its chip is empty).
  void open(const ButtonsConfig& config);
  /// A GPIO device appeared: opened now if they were asked for and are missing.
  void device_added(const std::string& what);
  bool is_open() const { return buttons_ != nullptr; }

 private:
  void on_events();

  EventLoop& loop_;
  PressHandler on_press_;
  ButtonsConfig config_;
  std::unique_ptr<drivers::GpioButtons> buttons_;
  EventLoop::Watch watch_;
};

}  // namespace lippmann::daemon
