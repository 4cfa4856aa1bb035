#pragma once
// Push buttons on GPIO lines through libgpiod v1 (Debian's 1.6): both-edge
// events, software debounce (the v1 kernel interface has none), short and
// long presses. One object owns the chip, the line requests, an epoll fd over
// their event fds and a timerfd for the debounce and long-press deadlines.
// libgpiod's objects are kept in the source (Lines), so that this header needs
// none of its headers: a build without libgpiod (LIPPMANN_WITH_GPIOD=OFF)
// compiles gpio_absent.cpp against it instead.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/unique_fd.h"
#include "drivers/press_detector.h"

namespace lippmann::drivers {

enum class GpioBias { AsIs, PullUp, PullDown, Disable };

struct ButtonConfig {
  std::string name;  ///< what the button does ("next_scene"), for logs and events
  std::string line;  ///< a line offset ("3") or a line name ("BUTTON_A")
};

struct GpioButtonsConfig {
  /// A path (/dev/gpiochip0), a name (gpiochip0), a label (gpio-sim.0-node0)
  /// or a number.
  std::string chip;
  std::vector<ButtonConfig> buttons;
  bool active_low = true;  ///< buttons that short the line to ground when pressed
  GpioBias bias = GpioBias::AsIs;
  std::int64_t debounce_ns = 30'000'000;
  std::int64_t long_press_ns = 1'500'000'000;
  std::string consumer = "lippmann";
};

struct ButtonEvent {
  std::size_t index = 0;  ///< into GpioButtonsConfig::buttons
  std::string name;
  Press press;
};

class GpioButtons {
 public:
  /// Opens the chip and requests the lines. Throws DeviceError naming the
  /// chip or the line when either is missing or busy: the daemon then runs
  /// without buttons.
  explicit GpioButtons(const GpioButtonsConfig& config);
  ~GpioButtons();
  GpioButtons(const GpioButtons&) = delete;
  GpioButtons& operator=(const GpioButtons&) = delete;

  /// Readable when an edge arrived or a debounce/long-press deadline passed.
  int poll_fd() const { return epoll_.get(); }
  /// Never blocks: the presses that became certain since the last call.
  std::vector<ButtonEvent> read();

  const std::string& chip_name() const { return chip_name_; }
  /// The offsets the buttons resolved to, in config order.
  std::vector<unsigned> offsets() const;

 private:
  struct Lines;  // the chip and the requested lines with their press detectors
  void arm_timer();

  GpioButtonsConfig config_;
  std::unique_ptr<Lines> lines_;
  std::string chip_name_;
  common::UniqueFd epoll_;
  common::UniqueFd timer_;
};

}  // namespace lippmann::drivers
