#include "drivers/press_detector.h"

#include <algorithm>
#include <stdexcept>

namespace lippmann::drivers {

PressDetector::PressDetector(std::int64_t debounce_ns, std::int64_t long_press_ns, bool initially_pressed)
    : debounce_ns_(debounce_ns),
      long_press_ns_(long_press_ns),
      raw_pressed_(initially_pressed),
      stable_pressed_(initially_pressed),
      long_reported_(initially_pressed) {  // held at start: not a press we saw begin
  if (debounce_ns < 0) throw std::invalid_argument("PressDetector: debounce_ns must be >= 0");
  if (long_press_ns <= debounce_ns) throw std::invalid_argument("PressDetector: long_press_ns must exceed debounce_ns");
}

std::optional<Press> PressDetector::on_edge(bool pressed, std::int64_t t_ns) {
  std::optional<Press> settled = poll(t_ns);
  if (pressed != raw_pressed_) {  // a repeated level (a missed edge) changes nothing
    raw_pressed_ = pressed;
    raw_since_ns_ = t_ns;
  }
  return settled;
}

std::optional<Press> PressDetector::poll(std::int64_t now_ns) {
  if (raw_pressed_ != stable_pressed_ && now_ns - raw_since_ns_ >= debounce_ns_) {
    stable_pressed_ = raw_pressed_;
    if (stable_pressed_) {
      press_start_ns_ = raw_since_ns_;
      long_reported_ = false;
    } else {
      const std::int64_t held = raw_since_ns_ - press_start_ns_;
      if (!long_reported_) {
        long_reported_ = true;
        // Released before the long deadline was polled: decide by the edges.
        return Press{held >= long_press_ns_ ? PressKind::Long : PressKind::Short, press_start_ns_, held};
      }
      return std::nullopt;
    }
  }
  if (stable_pressed_ && !long_reported_ && now_ns - press_start_ns_ >= long_press_ns_ &&
      (raw_pressed_ || raw_since_ns_ - press_start_ns_ >= long_press_ns_)) {
    long_reported_ = true;
    return Press{PressKind::Long, press_start_ns_, now_ns - press_start_ns_};
  }
  return std::nullopt;
}

std::optional<std::int64_t> PressDetector::next_deadline_ns() const {
  std::optional<std::int64_t> d;
  if (raw_pressed_ != stable_pressed_) d = raw_since_ns_ + debounce_ns_;
  if (stable_pressed_ && !long_reported_) {
    const std::int64_t long_at = press_start_ns_ + long_press_ns_;
    d = d ? std::min(*d, long_at) : long_at;
  }
  return d;
}

}  // namespace lippmann::drivers
