#include "drivers/gpio_buttons.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/timerfd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <ctime>
#include <gpiod.hpp>
#include <system_error>

#include "common/clock.h"
#include "drivers/device_error.h"

namespace lippmann::drivers {

namespace {

std::bitset<32> request_flags(const GpioButtonsConfig& c) {
  std::bitset<32> flags;
  if (c.active_low) flags |= gpiod::line_request::FLAG_ACTIVE_LOW;
  switch (c.bias) {
    case GpioBias::PullUp:
      flags |= gpiod::line_request::FLAG_BIAS_PULL_UP;
      break;
    case GpioBias::PullDown:
      flags |= gpiod::line_request::FLAG_BIAS_PULL_DOWN;
      break;
    case GpioBias::Disable:
      flags |= gpiod::line_request::FLAG_BIAS_DISABLE;
      break;
    case GpioBias::AsIs:
      break;
  }
  return flags;
}

// Kernels before 5.7 stamped v1 line events with CLOCK_REALTIME; later ones
// use CLOCK_MONOTONIC. A stamp far from monotonic now is the former: use now.
std::int64_t event_time_ns(const gpiod::line_event& e, std::int64_t now_ns) {
  const std::int64_t t = e.timestamp.count();
  return (t > now_ns + 1'000'000'000 || t < now_ns - 3600'000'000'000) ? now_ns : t;
}

}  // namespace

struct GpioButtons::Lines {
  struct Button {
    gpiod::line line;
    PressDetector detector;
  };
  gpiod::chip chip;
  std::vector<Button> buttons;
};

GpioButtons::GpioButtons(const GpioButtonsConfig& config) : config_(config), lines_(std::make_unique<Lines>()) {
  const std::string where = "GPIO chip '" + config.chip + "'";
  if (config.chip.empty()) throw DeviceError("(buttons)", "no GPIO chip named in the configuration");
  gpiod::chip& chip = lines_->chip;
  try {
    chip.open(config.chip, config.chip.front() == '/' ? gpiod::chip::OPEN_BY_PATH : gpiod::chip::OPEN_LOOKUP);
  } catch (const std::exception& e) {
    throw DeviceError(where, std::string("cannot open (") + e.what() + "); `gpiodetect` lists the chips");
  }
  if (!chip) throw DeviceError(where, "not found; `gpiodetect` lists the chips");
  chip_name_ = chip.name();

  epoll_.reset(::epoll_create1(EPOLL_CLOEXEC));
  timer_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC));
  if (!epoll_.valid() || !timer_.valid()) throw DeviceError(where, errno_message("epoll/timerfd", errno));
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = UINT64_MAX;
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, timer_.get(), &ev);

  for (std::size_t i = 0; i < config.buttons.size(); ++i) {
    const auto& b = config.buttons[i];
    const std::string line_where = where + " line '" + b.line + "' (button " + b.name + ")";
    gpiod::line line;
    unsigned offset = 0;
    const auto [end, ec] = std::from_chars(b.line.data(), b.line.data() + b.line.size(), offset);
    try {
      if (ec == std::errc() && end == b.line.data() + b.line.size()) {
        if (offset >= chip.num_lines())
          throw DeviceError(line_where, "no such line: the chip has " + std::to_string(chip.num_lines()) + " lines");
        line = chip.get_line(offset);
      } else {
        line = chip.find_line(b.line);
        if (!line) throw DeviceError(line_where, "no line of that name on " + chip_name_ + " (`gpioinfo` lists them)");
      }
      if (line.is_used()) throw DeviceError(line_where, "busy: already used by '" + line.consumer() + "'");
      line.request({config.consumer, gpiod::line_request::EVENT_BOTH_EDGES, request_flags(config)});
    } catch (const DeviceError&) {
      throw;
    } catch (const std::exception& e) {
      throw DeviceError(line_where, std::string("cannot request edge events: ") + e.what());
    }
    const int fd = line.event_get_fd();
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    ev.data.u64 = i;
    if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) != 0)
      throw DeviceError(line_where, errno_message("epoll_ctl", errno));
    const bool pressed = line.get_value() != 0;
    lines_->buttons.push_back({line, PressDetector(config.debounce_ns, config.long_press_ns, pressed)});
  }
}

GpioButtons::~GpioButtons() = default;

std::vector<unsigned> GpioButtons::offsets() const {
  std::vector<unsigned> out;
  for (const auto& b : lines_->buttons) out.push_back(b.line.offset());
  return out;
}

std::vector<ButtonEvent> GpioButtons::read() {
  std::vector<ButtonEvent> out;
  std::uint64_t expirations = 0;
  while (::read(timer_.get(), &expirations, sizeof expirations) > 0) {
  }
  for (std::size_t i = 0; i < lines_->buttons.size(); ++i) {
    Lines::Button& b = lines_->buttons[i];
    pollfd p{b.line.event_get_fd(), POLLIN, 0};
    while (::poll(&p, 1, 0) == 1 && (p.revents & POLLIN)) {
      const std::int64_t now = common::monotonic_now_ns();
      for (const auto& e : b.line.event_read_multiple()) {
        const bool pressed = e.event_type == gpiod::line_event::RISING_EDGE;  // logical: active-low applied
        if (auto press = b.detector.on_edge(pressed, event_time_ns(e, now)))
          out.push_back({i, config_.buttons[i].name, *press});
      }
    }
    // The v1 interface reads the level some time after the edge; a final
    // level it missed would leave the button stuck. Trust the line now.
    const std::int64_t now = common::monotonic_now_ns();
    if (auto press = b.detector.on_edge(b.line.get_value() != 0, now))
      out.push_back({i, config_.buttons[i].name, *press});
    if (auto press = b.detector.poll(now)) out.push_back({i, config_.buttons[i].name, *press});
  }
  arm_timer();
  return out;
}

void GpioButtons::arm_timer() {
  std::optional<std::int64_t> deadline;
  for (const auto& b : lines_->buttons) {
    if (auto d = b.detector.next_deadline_ns()) deadline = deadline ? std::min(*deadline, *d) : *d;
  }
  itimerspec spec{};
  if (deadline) {
    const std::int64_t t = std::max<std::int64_t>(*deadline, 1);
    spec.it_value.tv_sec = t / 1'000'000'000;
    spec.it_value.tv_nsec = t % 1'000'000'000;
  }
  ::timerfd_settime(timer_.get(), TFD_TIMER_ABSTIME, &spec, nullptr);
}

}  // namespace lippmann::drivers
